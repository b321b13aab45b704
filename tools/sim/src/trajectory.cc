#include "cairn/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "cairn/sim/random.h"

namespace cairn::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr int kSamplesPerTrack = 8;
constexpr double kArriveM = 0.03;
constexpr double kTurnInPlaceRad = 5.0 * kDegToRad;

double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

using TrackLine = Trajectory::TrackLine;

// Rests a rigid track on the upper convex hull of its contact heights around s = 0.
TrackLine rest_track(const World& world, const Eigen::Vector2d& centre, const Eigen::Vector2d& forward,
                     double length, double max_step, const TrackLine& previous) {
  std::array<double, kSamplesPerTrack> s{};
  std::array<double, kSamplesPerTrack> h{};
  for (int k = 0; k < kSamplesPerTrack; ++k) {
    const auto i = static_cast<std::size_t>(k);
    s[i] = -length / 2.0 + length * (k + 0.5) / kSamplesPerTrack;
    const Eigen::Vector2d xy = centre + forward * s[i];
    const double top = previous.at(s[i]) + max_step;
    const auto hit = world.cast(Eigen::Vector3d(xy.x(), xy.y(), top), Eigen::Vector3d(0, 0, -1), max_step + 3.0);
    h[i] = hit ? top - hit->distance_m : -std::numeric_limits<double>::infinity();
  }
  TrackLine best = previous;
  double best_value = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < kSamplesPerTrack / 2; ++i) {
    for (std::size_t j = kSamplesPerTrack / 2; j < kSamplesPerTrack; ++j) {
      if (!std::isfinite(h[i]) || !std::isfinite(h[j])) continue;
      const double slope = (h[j] - h[i]) / (s[j] - s[i]);
      const double value = h[i] - slope * s[i];
      if (value > best_value + 1e-9) {
        best_value = value;
        best = {value, slope};
      }
    }
  }
  if (!std::isfinite(best_value)) {  // one side over a hole: rest on the highest contact
    for (std::size_t i = 0; i < kSamplesPerTrack; ++i) {
      if (std::isfinite(h[i]) && h[i] > best_value) best_value = h[i];
    }
    if (std::isfinite(best_value)) best = {best_value, 0.0};
  }
  return best;
}

}  // namespace

Trajectory::Trajectory(const World& world, const RobotOptions& robot, double duration_s, std::uint64_t seed)
    : world_(world), robot_(robot), random_(seed, kStreamTrajectory), duration_s_(duration_s) {
  total_steps_ = static_cast<std::size_t>(std::ceil((duration_s + 0.1) / kStepS)) + 1;
  states_.reserve(robot.drive == DriveMode::kScripted ? total_steps_ : std::min<std::size_t>(total_steps_, 1 << 22));
  x_ = robot.start_m.x();
  y_ = robot.start_m.y();
  yaw_ = robot.start_yaw_deg * kDegToRad;
  left_line_ = {robot.start_z_m, 0.0};
  right_line_ = {robot.start_z_m, 0.0};
  z_f_ = robot.start_z_m;
  if (robot.drive == DriveMode::kScripted) {
    while (states_.size() < total_steps_) step();
  } else {
    step();  // the state at t = 0
  }
}

void Trajectory::extend_to(double t_s) {
  const double steps = std::ceil(std::max(t_s, 0.0) / kStepS) + 1.0;
  const std::size_t wanted = steps >= static_cast<double>(total_steps_) ? total_steps_ : static_cast<std::size_t>(steps);
  while (states_.size() < wanted) step();
}

void Trajectory::push_command(const TrackDriveCommand& command) {
  ++commands_received_;
  pending_.push_back(command);
}

void Trajectory::path_controller(double& v, double& w) {
  const double dt = kStepS;
  const double turn_rate = robot_.turn_rate_deg_s * kDegToRad;
  for (std::size_t guard = 0; guard <= robot_.path.size() && path_index_ < robot_.path.size(); ++guard) {
    const PathStep& step = robot_.path[path_index_];
    if (!step.to_m) {
      if (waited_ < step.wait_s) {
        waited_ += dt;
        break;
      }
    } else {
      const Eigen::Vector2d d = *step.to_m - Eigen::Vector2d(x_, y_);
      if (d.norm() > kArriveM) {
        const double err = wrap_angle(std::atan2(d.y(), d.x()) - yaw_);
        if (std::abs(err) > kTurnInPlaceRad) {
          w = std::clamp(err / dt, -turn_rate, turn_rate);
        } else {
          v = std::min(step.speed_m_s, d.norm() / dt);
          w = std::clamp(3.0 * err, -turn_rate, turn_rate);
        }
        break;
      }
    }
    waited_ = 0.0;
    ++path_index_;
    if (path_index_ == robot_.path.size() && robot_.loop_path) path_index_ = 0;
  }
}

void Trajectory::drive_controller(double& v, double& w) {
  const double t = static_cast<double>(states_.size()) * kStepS;
  std::size_t used = 0;
  while (used < pending_.size() && pending_[used].t_s <= t + 1e-12) {
    const TrackDriveCommand& c = pending_[used++];
    const double target = std::clamp(c.speed_m_s, -robot_.max_track_speed_m_s, robot_.max_track_speed_m_s);
    (c.left ? left_target_m_s_ : right_target_m_s_) = std::isfinite(target) ? target : 0.0;
    last_command_s_ = t;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
  if (t - last_command_s_ > robot_.command_timeout_s) {
    left_target_m_s_ = 0.0;
    right_target_m_s_ = 0.0;
  }
  const double max_change = robot_.max_track_acceleration_m_s2 * kStepS;
  left_speed_m_s_ += std::clamp(left_target_m_s_ - left_speed_m_s_, -max_change, max_change);
  right_speed_m_s_ += std::clamp(right_target_m_s_ - right_speed_m_s_, -max_change, max_change);
  v = (left_speed_m_s_ + right_speed_m_s_) / 2.0;
  w = (right_speed_m_s_ - left_speed_m_s_) / robot_.track_width_m;
}

void Trajectory::step() {
  const double dt = kStepS;
  const double half_width = robot_.track_width_m / 2.0;
  // Controller: commanded forward speed v and yaw rate w.
  double v = 0.0;
  double w = 0.0;
  if (robot_.drive == DriveMode::kScripted) {
    path_controller(v, w);
  } else {
    drive_controller(v, w);
  }
  const double v_left = v - w * half_width;
  const double v_right = v + w * half_width;
  // Slip: the ground gives way under the tracks; the encoders still see the track speeds.
  double slip = 0.0;
  for (const SlipRegion& r : robot_.slip_regions) {
    if (x_ >= r.min_m.x() && x_ <= r.max_m.x() && y_ >= r.min_m.y() && y_ <= r.max_m.y()) {
      slip_noise_ += (-slip_noise_ * dt / 0.5) + r.jitter * std::sqrt(2.0 * dt / 0.5) * random_.gaussian();
      slip = std::clamp(r.slip + slip_noise_, 0.0, 0.95);
      break;
    }
  }
  // Terrain contact.
  const Eigen::Vector2d forward(std::cos(yaw_), std::sin(yaw_));
  const Eigen::Vector2d lateral(-forward.y(), forward.x());
  const Eigen::Vector2d centre(x_, y_);
  left_line_ = rest_track(world_, centre + lateral * half_width, forward, robot_.track_length_m, robot_.max_step_m,
                          left_line_);
  right_line_ = rest_track(world_, centre - lateral * half_width, forward, robot_.track_length_m, robot_.max_step_m,
                           right_line_);
  const double z = (left_line_.z0 + right_line_.z0) / 2.0;
  const double roll = std::atan2(left_line_.z0 - right_line_.z0, robot_.track_width_m);
  const double pitch = -std::atan((left_line_.slope + right_line_.slope) / 2.0);
  const double alpha = robot_.smoothing_s > 0.0 ? dt / (robot_.smoothing_s + dt) : 1.0;
  if (states_.empty()) {
    z_f_ = z;
    roll_f_ = roll;
    pitch_f_ = pitch;
  } else {
    z_f_ += alpha * (z - z_f_);
    roll_f_ += alpha * (roll - roll_f_);
    pitch_f_ += alpha * (pitch - pitch_f_);
  }
  const Rigid3d body = Rigid3d::from_translation_rpy(Eigen::Vector3d(x_, y_, z_f_), roll_f_, pitch_f_, yaw_);
  RobotState state;
  state.T_world_base = Rigid3d(body * Eigen::Vector3d(0.0, 0.0, robot_.base_height_m), body.rotation());
  state.left_track_m_s = v_left;
  state.right_track_m_s = v_right;
  state.left_track_m = left_travel_;
  state.right_track_m = right_travel_;
  states_.push_back(state);
  // Integrate the actual motion.
  const double v_actual = v * (1.0 - slip);
  const double w_actual = w * (1.0 - slip);
  x_ += v_actual * std::cos(pitch_f_) * std::cos(yaw_) * dt;
  y_ += v_actual * std::cos(pitch_f_) * std::sin(yaw_) * dt;
  yaw_ = wrap_angle(yaw_ + w_actual * dt);
  distance_m_ += std::abs(v_actual * std::cos(pitch_f_)) * dt;
  left_travel_ += v_left * dt;
  right_travel_ += v_right * dt;
}

RobotState Trajectory::at(double t_s) const {
  if (states_.size() < total_steps_ && t_s > computed_s() + 1e-9) {
    throw std::logic_error(fmt::format("trajectory queried at {:.4f} s, computed to {:.4f} s", t_s, computed_s()));
  }
  if (states_.size() == 1) return states_.front();
  const double u = std::clamp(t_s / kStepS, 0.0, static_cast<double>(states_.size() - 1));
  const auto i = std::min(static_cast<std::size_t>(u), states_.size() - 2);
  const double f = u - static_cast<double>(i);
  const RobotState& a = states_[i];
  const RobotState& b = states_[i + 1];
  RobotState out = f < 0.5 ? a : b;
  out.T_world_base = Rigid3d((1.0 - f) * a.T_world_base.translation() + f * b.T_world_base.translation(),
                             a.T_world_base.rotation().slerp(f, b.T_world_base.rotation()));
  out.left_track_m = (1.0 - f) * a.left_track_m + f * b.left_track_m;
  out.right_track_m = (1.0 - f) * a.right_track_m + f * b.right_track_m;
  return out;
}

void Trajectory::write_tum(const std::filesystem::path& file, double rate_hz, double start_time_s) const {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(fmt::format("cannot write ground truth '{}'", file.string()));
  out << "# cairn-sim ground truth: base_link in the world frame (TUM: t x y z qx qy qz qw)\n";
  const auto n = static_cast<std::int64_t>(std::floor(std::min(duration_s_, computed_s()) * rate_hz + 1e-9));
  for (std::int64_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const Rigid3d p = pose(t);
    const Eigen::Quaterniond& q = p.rotation();
    out << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", start_time_s + t,
                       p.translation().x(), p.translation().y(), p.translation().z(), q.x(), q.y(), q.z(), q.w());
  }
}

}  // namespace cairn::sim
