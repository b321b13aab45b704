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

struct TrackLine {
  double z0 = 0.0;     // height under the track centre
  double slope = 0.0;  // dz/ds along the heading
  double at(double s) const { return z0 + slope * s; }
};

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
    : duration_s_(duration_s) {
  Random random(seed, kStreamTrajectory);
  const double dt = kStepS;
  const auto steps = static_cast<std::size_t>(std::ceil((duration_s + 0.1) / dt)) + 1;
  states_.reserve(steps);
  double x = robot.start_m.x();
  double y = robot.start_m.y();
  double yaw = robot.start_yaw_deg * kDegToRad;
  const double half_width = robot.track_width_m / 2.0;
  const double turn_rate = robot.turn_rate_deg_s * kDegToRad;
  TrackLine left{robot.start_z_m, 0.0};
  TrackLine right{robot.start_z_m, 0.0};
  bool first = true;
  double z_f = robot.start_z_m;
  double roll_f = 0.0;
  double pitch_f = 0.0;
  double slip_noise = 0.0;
  std::size_t step_index = 0;
  double waited = 0.0;
  double left_travel = 0.0;
  double right_travel = 0.0;
  for (std::size_t n = 0; n < steps; ++n) {
    // Controller: commanded forward speed v and yaw rate w.
    double v = 0.0;
    double w = 0.0;
    for (std::size_t guard = 0; guard <= robot.path.size() && step_index < robot.path.size(); ++guard) {
      const PathStep& step = robot.path[step_index];
      if (!step.to_m) {
        if (waited < step.wait_s) {
          waited += dt;
          break;
        }
      } else {
        const Eigen::Vector2d d = *step.to_m - Eigen::Vector2d(x, y);
        if (d.norm() > kArriveM) {
          const double err = wrap_angle(std::atan2(d.y(), d.x()) - yaw);
          if (std::abs(err) > kTurnInPlaceRad) {
            w = std::clamp(err / dt, -turn_rate, turn_rate);
          } else {
            v = std::min(step.speed_m_s, d.norm() / dt);
            w = std::clamp(3.0 * err, -turn_rate, turn_rate);
          }
          break;
        }
      }
      waited = 0.0;
      ++step_index;
      if (step_index == robot.path.size() && robot.loop_path) step_index = 0;
    }
    const double v_left = v - w * half_width;
    const double v_right = v + w * half_width;
    // Slip: the ground gives way under the tracks; the encoders still see the commanded speeds.
    double slip = 0.0;
    for (const SlipRegion& r : robot.slip_regions) {
      if (x >= r.min_m.x() && x <= r.max_m.x() && y >= r.min_m.y() && y <= r.max_m.y()) {
        slip_noise += (-slip_noise * dt / 0.5) + r.jitter * std::sqrt(2.0 * dt / 0.5) * random.gaussian();
        slip = std::clamp(r.slip + slip_noise, 0.0, 0.95);
        break;
      }
    }
    // Terrain contact.
    const Eigen::Vector2d forward(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d lateral(-forward.y(), forward.x());
    const Eigen::Vector2d centre(x, y);
    left = rest_track(world, centre + lateral * half_width, forward, robot.track_length_m, robot.max_step_m, left);
    right = rest_track(world, centre - lateral * half_width, forward, robot.track_length_m, robot.max_step_m, right);
    const double z = (left.z0 + right.z0) / 2.0;
    const double roll = std::atan2(left.z0 - right.z0, robot.track_width_m);
    const double pitch = -std::atan((left.slope + right.slope) / 2.0);
    const double alpha = robot.smoothing_s > 0.0 ? dt / (robot.smoothing_s + dt) : 1.0;
    if (first) {
      z_f = z;
      roll_f = roll;
      pitch_f = pitch;
      first = false;
    } else {
      z_f += alpha * (z - z_f);
      roll_f += alpha * (roll - roll_f);
      pitch_f += alpha * (pitch - pitch_f);
    }
    const Rigid3d body = Rigid3d::from_translation_rpy(Eigen::Vector3d(x, y, z_f), roll_f, pitch_f, yaw);
    RobotState state;
    state.T_world_base =
        Rigid3d(body * Eigen::Vector3d(0.0, 0.0, robot.base_height_m), body.rotation());
    state.left_track_m_s = v_left;
    state.right_track_m_s = v_right;
    state.left_track_m = left_travel;
    state.right_track_m = right_travel;
    states_.push_back(state);
    // Integrate the actual motion.
    const double v_actual = v * (1.0 - slip);
    const double w_actual = w * (1.0 - slip);
    x += v_actual * std::cos(pitch_f) * std::cos(yaw) * dt;
    y += v_actual * std::cos(pitch_f) * std::sin(yaw) * dt;
    yaw = wrap_angle(yaw + w_actual * dt);
    distance_m_ += std::abs(v_actual * std::cos(pitch_f)) * dt;
    left_travel += v_left * dt;
    right_travel += v_right * dt;
  }
}

RobotState Trajectory::at(double t_s) const {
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
  const auto n = static_cast<std::int64_t>(std::floor(duration_s_ * rate_hz + 1e-9));
  for (std::int64_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const Rigid3d p = pose(t);
    const Eigen::Quaterniond& q = p.rotation();
    out << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", start_time_s + t,
                       p.translation().x(), p.translation().y(), p.translation().z(), q.x(), q.y(), q.z(), q.w());
  }
}

}  // namespace cairn::sim
