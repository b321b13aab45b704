#include "cairn/estimation/wheel_inertial_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include "cairn/estimation/imu_factors.h"
#include "window_factors.h"

namespace cairn::estimation {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct WheelInertialOdometry::Keyframe {
  Time time;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Vector6d b = Vector6d::Zero();  // gyro, accel
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // raw rate at this time (lever-arm term of eq. 5.5)
  bool at_rest = false;
  bool track_resolved = false;
  std::optional<Eigen::Vector3d> track_velocity_in_base;  // u of track_velocity_factor.h
  std::optional<ImuPreintegration> from_previous;         // interval (previous keyframe, this one)
};

struct WheelInertialOdometry::Window {
  struct TrackEntry {
    Time time;
    double left;
    double right;
  };
  struct Prior {
    Time time;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    Eigen::Vector3d v;
    Vector6d b;
  };
  std::deque<Keyframe> keyframes;
  std::optional<ImuPreintegration> open;  // newest keyframe -> newest IMU sample
  std::optional<Prior> prior;             // on the oldest keyframe
  std::deque<TrackEntry> tracks;
  Time next_keyframe_time;
  Eigen::Vector3d last_gyro = Eigen::Vector3d::Zero();
  // Initialisation: sums over the current at-rest stretch.
  std::optional<Time> rest_since;
  Eigen::Vector3d gyro_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_sum = Eigen::Vector3d::Zero();
  std::size_t rest_count = 0;
};

namespace {

ImuBias to_bias(const Vector6d& b) {
  ImuBias out;
  out.gyro_rad_s = b.head<3>();
  out.accel_m_s2 = b.tail<3>();
  return out;
}

struct NavState {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  Eigen::Vector3d v;
};

// The state at pre.end_time() from the state at pre.start_time() (inverse of eq. 5.1-5.3 at zero residual).
NavState predict(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Eigen::Vector3d& v, const Vector6d& b,
                 const ImuPreintegration& pre, const Eigen::Vector3d& g) {
  const PreintegratedDelta d = pre.corrected(to_bias(b));
  const double dt = pre.delta_time_s();
  NavState out;
  out.q = (q * d.rotation).normalized();
  out.v = v + g * dt + q * d.velocity_m_s;
  out.p = p + v * dt + 0.5 * g * dt * dt + q * d.position_m;
  return out;
}

void require(bool condition, const char* message) {
  if (!condition) {
    throw std::invalid_argument(message);
  }
}

}  // namespace

WheelInertialOdometry::WheelInertialOdometry(const WheelInertialOdometryOptions& options)
    : options_(options), window_(std::make_unique<Window>()), detector_(options.steady_state) {
  validate(options.tracks);
  require(options.keyframe_rate_hz > 0.0, "WheelInertialOdometryOptions.keyframe_rate_hz must be > 0");
  require(options.window_size >= 2, "WheelInertialOdometryOptions.window_size must be >= 2");
  require(options.max_solver_iterations >= 1, "WheelInertialOdometryOptions.max_solver_iterations must be >= 1");
  require(options.init_static_duration_s > 0.0, "WheelInertialOdometryOptions.init_static_duration_s must be > 0");
  require(options.init_max_gyro_rate_rad_s > 0.0, "WheelInertialOdometryOptions.init_max_gyro_rate_rad_s must be > 0");
  require(options.zero_velocity_sigma_m_s > 0.0 && options.zero_rotation_sigma_rad > 0.0 &&
              options.zero_translation_sigma_m > 0.0,
          "WheelInertialOdometryOptions.zero_*_sigma must be > 0");
  require(options.prior_position_sigma_m > 0.0 && options.prior_rotation_sigma_rad > 0.0 &&
              options.prior_velocity_sigma_m_s > 0.0 && options.prior_gyro_bias_sigma_rad_s > 0.0 &&
              options.prior_accel_bias_sigma_m_s2 > 0.0,
          "WheelInertialOdometryOptions.prior_*_sigma must be > 0");
  require(options.history_duration_s > 0.0, "WheelInertialOdometryOptions.history_duration_s must be > 0");
  require(options.encoder_max_gap_s > 0.0, "WheelInertialOdometryOptions.encoder_max_gap_s must be > 0");
  // Throws on invalid noise densities.
  ImuPreintegration check(options.imu_noise, ImuBias{}, Time(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  if (options.threaded_solver) {
    worker_ = std::thread([this] { worker_loop(); });
  }
}

WheelInertialOdometry::~WheelInertialOdometry() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  solver_cv_.notify_all();
  if (worker_.joinable()) {
    worker_.join();
  }
}

Result<void> WheelInertialOdometry::add_imu(const ImuSample& sample) {
  const Time time = sample.receive_time;
  bool solve_now = false;
  {
    const std::lock_guard lock(mutex_);
    if (!sample.angular_velocity_rad_s.allFinite() || !sample.linear_acceleration_m_s2.allFinite()) {
      ++stats_.imu_rejected;
      return Error{"non-finite IMU sample"};
    }
    if (last_imu_time_ && time <= *last_imu_time_) {
      ++stats_.imu_rejected;
      return Error{"IMU sample not after the previous one"};
    }
    last_imu_time_ = time;
    ++stats_.imu_samples;
    const Eigen::Vector3d& gyro = sample.angular_velocity_rad_s;
    const Eigen::Vector3d& accel = sample.linear_acceleration_m_s2;
    detector_.add_imu(time, gyro, accel);
    window_->last_gyro = gyro;
    if (!stats_.initialised) {
      try_initialise(time);
      if (stats_.initialised) {
        window_->open.emplace(options_.imu_noise, to_bias(window_->keyframes.back().b), time, gyro, accel);
        publish_locked(time, gyro);
      }
      return {};
    }
    // Cannot fail: time and values were checked above.
    (void)window_->open->integrate(time, gyro, accel);
    if (time >= window_->next_keyframe_time) {
      create_keyframe(time, gyro, accel);
      if (options_.threaded_solver) {
        solve_requested_ = true;
        solver_cv_.notify_one();
      } else {
        solve_now = true;
      }
    }
    publish_locked(time, gyro);
  }
  if (solve_now) {
    solve_once();
  }
  return {};
}

Result<void> WheelInertialOdometry::add_track_encoders(const TrackEncoderSample& sample) {
  const std::lock_guard lock(mutex_);
  if (!std::isfinite(sample.left_velocity_m_s) || !std::isfinite(sample.right_velocity_m_s)) {
    ++stats_.track_rejected;
    return Error{"non-finite track velocity"};
  }
  if (last_track_time_ && sample.receive_time <= *last_track_time_) {
    ++stats_.track_rejected;
    return Error{"track sample not after the previous one"};
  }
  last_track_time_ = sample.receive_time;
  ++stats_.track_samples;
  detector_.add_tracks(sample.receive_time, sample.left_velocity_m_s, sample.right_velocity_m_s);
  window_->tracks.push_back({sample.receive_time, sample.left_velocity_m_s, sample.right_velocity_m_s});
  // Keep what the window can still ask for.
  const Time keep_from = window_->keyframes.empty()
                             ? sample.receive_time - Duration::seconds(1.0)
                             : window_->keyframes.front().time - Duration::seconds(options_.encoder_max_gap_s);
  while (window_->tracks.size() > 2 && window_->tracks[1].time < keep_from) {
    window_->tracks.pop_front();
  }
  return {};
}

void WheelInertialOdometry::try_initialise(Time time) {
  Window& w = *window_;
  const std::optional<ImuWindowStatistics> s = detector_.imu_statistics();
  if (!detector_.imu_at_rest() || !s || s->mean_gyro_rad_s.norm() > options_.init_max_gyro_rate_rad_s) {
    w.rest_since.reset();
    w.gyro_sum.setZero();
    w.accel_sum.setZero();
    w.rest_count = 0;
    return;
  }
  if (!w.rest_since) {
    w.rest_since = time;
  }
  w.gyro_sum += s->mean_gyro_rad_s;  // means of overlapping windows: a smoothed average
  w.accel_sum += s->mean_accel_m_s2;
  ++w.rest_count;
  if ((time - *w.rest_since).to_seconds() + options_.steady_state.window_s < options_.init_static_duration_s) {
    return;
  }
  const double n = static_cast<double>(w.rest_count);
  const Eigen::Vector3d mean_accel = w.accel_sum / n;
  Keyframe k;
  k.time = time;
  // At rest the accelerometer reads -R^T g: rotate it onto "up".
  k.q = Eigen::Quaterniond::FromTwoVectors(mean_accel, -options_.gravity_m_s2).normalized();
  const Eigen::Vector3d t_imu_base = options_.tracks.T_base_imu.inverse().translation();
  k.p = -(k.q * t_imu_base);
  k.b.head<3>() = w.gyro_sum / n;
  k.gyro = w.last_gyro;
  // A quiet IMU is also what a robot driving steadily on level ground reads: with fresh encoders the
  // first velocity is theirs and the state is at rest only if they stand too. Without encoders the
  // quiet IMU is taken as rest (nothing better is known).
  const double gap = options_.encoder_max_gap_s;
  if (!w.tracks.empty() && std::abs((time - w.tracks.back().time).to_seconds()) <= gap) {
    const Window::TrackEntry& e = w.tracks.back();
    const Eigen::Vector3d u = imu_velocity_in_base_from_tracks(e.left, e.right, k.gyro - k.b.head<3>(),
                                                               options_.tracks.T_base_imu);
    k.v = k.q * (options_.tracks.T_base_imu.rotation().conjugate() * u);
    k.at_rest = detector_.at_rest();
  } else {
    k.at_rest = true;
  }
  w.prior = Window::Prior{k.time, k.p, k.q, k.v, k.b};
  ++stats_.keyframes;
  if (k.at_rest) {
    ++stats_.rest_keyframes;
  }
  w.keyframes.push_back(std::move(k));
  w.next_keyframe_time = time + Duration::seconds(1.0 / options_.keyframe_rate_hz);
  stats_.initialised = true;
}

void WheelInertialOdometry::create_keyframe(Time time, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  Window& w = *window_;
  const Keyframe& newest = w.keyframes.back();
  const NavState s = predict(newest.p, newest.q, newest.v, newest.b, *w.open, options_.gravity_m_s2);
  Keyframe k;
  k.time = time;
  k.p = s.p;
  k.q = s.q;
  k.v = s.v;
  k.b = newest.b;
  k.gyro = gyro;
  k.at_rest = options_.use_steady_state_updates && detector_.at_rest();
  k.from_previous = std::move(w.open);
  w.open.emplace(options_.imu_noise, to_bias(k.b), time, gyro, accel);
  if (k.at_rest) {
    ++stats_.rest_keyframes;
  }
  w.keyframes.push_back(std::move(k));
  ++stats_.keyframes;
  const Duration interval = Duration::seconds(1.0 / options_.keyframe_rate_hz);
  w.next_keyframe_time += interval;
  if (w.next_keyframe_time <= time) {
    w.next_keyframe_time = time + interval;  // after a gap in the IMU stream
  }
  while (w.keyframes.size() > static_cast<std::size_t>(options_.window_size)) {
    w.keyframes.pop_front();
    Keyframe& oldest = w.keyframes.front();
    oldest.from_previous.reset();
    w.prior = Window::Prior{oldest.time, oldest.p, oldest.q, oldest.v, oldest.b};
  }
}

void WheelInertialOdometry::publish_locked(Time time, const Eigen::Vector3d& gyro) {
  const Keyframe& newest = window_->keyframes.back();
  NavState s{newest.p, newest.q, newest.v};
  if (window_->open && window_->open->sample_count() > 1) {
    s = predict(newest.p, newest.q, newest.v, newest.b, *window_->open, options_.gravity_m_s2);
  }
  const Rigid3d& T_base_imu = options_.tracks.T_base_imu;
  const Rigid3d T_imu_base = T_base_imu.inverse();
  const Eigen::Vector3d omega_imu = gyro - newest.b.head<3>();
  OdometryState out;
  out.time = time;
  out.T_odom_base = Rigid3d(s.p, s.q) * T_imu_base;
  out.linear_velocity_odom_m_s = s.v + s.q * omega_imu.cross(T_imu_base.translation());
  out.angular_velocity_base_rad_s = T_base_imu.rotation() * omega_imu;
  out.bias = to_bias(newest.b);
  out.at_rest = newest.at_rest;
  latest_ = out;
  if (history_.empty() || time > history_.end_time()) {
    (void)history_.add(time, Pose3<double>{s.p, s.q});
  }
  // Trim rarely (amortised O(1)): erase from the front of a vector is linear.
  const Time horizon = time - Duration::seconds(options_.history_duration_s);
  if (!history_.empty() && history_.start_time() < horizon - Duration::seconds(options_.history_duration_s)) {
    history_.trim_before(horizon);
  }
}

void WheelInertialOdometry::solve_once() {
  std::vector<Keyframe> snapshot;
  std::optional<Window::Prior> prior;
  {
    std::unique_lock lock(mutex_);
    Window& w = *window_;
    if (w.keyframes.size() < 2) {
      solving_ = false;
      idle_cv_.notify_all();
      return;
    }
    solving_ = true;
    // Eq. 5.5 measurements from the encoder samples around each keyframe (they may arrive late).
    for (std::size_t i = 0; i < w.keyframes.size(); ++i) {
      Keyframe& k = w.keyframes[i];
      if (k.track_resolved) {
        continue;
      }
      const auto after = std::lower_bound(w.tracks.begin(), w.tracks.end(), k.time,
                                          [](const Window::TrackEntry& e, Time t) { return e.time < t; });
      const double gap = options_.encoder_max_gap_s;
      std::optional<std::pair<double, double>> lr;
      if (after != w.tracks.end() && after != w.tracks.begin() && (after->time - k.time).to_seconds() <= gap &&
          (k.time - std::prev(after)->time).to_seconds() <= gap) {
        const auto before = std::prev(after);
        const double span = static_cast<double>((after->time - before->time).ns());
        const double a = span > 0 ? static_cast<double>((k.time - before->time).ns()) / span : 0.0;
        lr = std::make_pair(before->left + a * (after->left - before->left),
                            before->right + a * (after->right - before->right));
        k.track_resolved = true;
      } else if (i + 1 < w.keyframes.size()) {
        // Not bracketed and no longer the newest: take the nearest sample within the gap, or none.
        std::optional<Window::TrackEntry> nearest;
        if (after != w.tracks.end() && (after->time - k.time).to_seconds() <= gap) {
          nearest = *after;
        } else if (after != w.tracks.begin() && (k.time - std::prev(after)->time).to_seconds() <= gap) {
          nearest = *std::prev(after);
        }
        if (nearest) {
          lr = std::make_pair(nearest->left, nearest->right);
        }
        k.track_resolved = true;
      }
      if (lr) {
        k.track_velocity_in_base = imu_velocity_in_base_from_tracks(lr->first, lr->second, k.gyro - k.b.head<3>(),
                                                                    options_.tracks.T_base_imu);
      }
    }
    // Re-integrate intervals whose start bias moved far from their linearisation point.
    for (std::size_t i = 1; i < w.keyframes.size(); ++i) {
      ImuPreintegration& pre = *w.keyframes[i].from_previous;
      const ImuBias current = to_bias(w.keyframes[i - 1].b);
      if ((current.gyro_rad_s - pre.linearisation_bias().gyro_rad_s).norm() > options_.relinearise_gyro_bias_rad_s ||
          (current.accel_m_s2 - pre.linearisation_bias().accel_m_s2).norm() > options_.relinearise_accel_bias_m_s2) {
        pre.reintegrate(current);
      }
    }
    snapshot.assign(w.keyframes.begin(), w.keyframes.end());
    prior = w.prior;
  }

  const auto start = std::chrono::steady_clock::now();
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::EigenQuaternionManifold quaternion_manifold;
  for (Keyframe& k : snapshot) {
    problem.AddParameterBlock(k.p.data(), 3);
    problem.AddParameterBlock(k.q.coeffs().data(), 4, &quaternion_manifold);
    problem.AddParameterBlock(k.v.data(), 3);
    problem.AddParameterBlock(k.b.data(), 6);
  }
  if (prior && prior->time == snapshot.front().time) {
    internal::StatePriorSigmas sigmas;
    sigmas.position_m = options_.prior_position_sigma_m;
    sigmas.rotation_rad = options_.prior_rotation_sigma_rad;
    sigmas.velocity_m_s = options_.prior_velocity_sigma_m_s;
    sigmas.gyro_bias_rad_s = options_.prior_gyro_bias_sigma_rad_s;
    sigmas.accel_bias_m_s2 = options_.prior_accel_bias_sigma_m_s2;
    Keyframe& k = snapshot.front();
    problem.AddResidualBlock(internal::make_state_prior_cost(prior->p, prior->q, prior->v, prior->b, sigmas), nullptr,
                             k.p.data(), k.q.coeffs().data(), k.v.data(), k.b.data());
  } else {
    // No prior for this oldest state (cannot happen after initialisation): fix it to hold the gauge.
    problem.SetParameterBlockConstant(snapshot.front().p.data());
    problem.SetParameterBlockConstant(snapshot.front().q.coeffs().data());
  }
  for (std::size_t i = 0; i < snapshot.size(); ++i) {
    Keyframe& k = snapshot[i];
    if (i > 0) {
      Keyframe& prev = snapshot[i - 1];
      problem.AddResidualBlock(make_imu_preintegration_cost(*k.from_previous, options_.gravity_m_s2), nullptr,
                               prev.p.data(), prev.q.coeffs().data(), prev.v.data(), prev.b.data(), k.p.data(),
                               k.q.coeffs().data(), k.v.data());
      problem.AddResidualBlock(make_bias_random_walk_cost(options_.imu_noise, k.from_previous->delta_time_s()),
                               nullptr, prev.b.data(), k.b.data());
      if (k.at_rest && prev.at_rest) {
        problem.AddResidualBlock(
            internal::make_zero_motion_cost(options_.zero_rotation_sigma_rad, options_.zero_translation_sigma_m),
            nullptr, prev.p.data(), prev.q.coeffs().data(), k.p.data(), k.q.coeffs().data());
      }
    }
    if (k.track_velocity_in_base) {
      ceres::LossFunction* loss = options_.tracks.huber_threshold_sigma > 0.0
                                      ? new ceres::HuberLoss(options_.tracks.huber_threshold_sigma)
                                      : nullptr;
      problem.AddResidualBlock(make_track_velocity_cost(*k.track_velocity_in_base, options_.tracks), loss,
                               k.q.coeffs().data(), k.v.data());
    }
    if (k.at_rest) {
      problem.AddResidualBlock(internal::make_zero_velocity_cost(options_.zero_velocity_sigma_m_s), nullptr,
                               k.v.data());
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // The window's normal equations are block-banded: a sparse Cholesky is several times faster than dense.
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else {
    solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  solver_options.max_num_iterations = options_.max_solver_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  const double solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // IMU-rate poses over the solved window, each sample predicted from its solved keyframe (computed
  // before taking the lock; only the assignment below holds it).
  std::vector<std::pair<Time, Pose3<double>>> refined;
  for (std::size_t i = 1; i < snapshot.size(); ++i) {
    const Keyframe& from = snapshot[i - 1];
    const std::vector<ImuPreintegration::Sample>& samples = snapshot[i].from_previous->samples();
    ImuPreintegration partial(options_.imu_noise, to_bias(from.b), samples.front().time, samples.front().gyro,
                              samples.front().accel);
    for (std::size_t n = 1; n < samples.size(); ++n) {
      (void)partial.integrate(samples[n].time, samples[n].gyro, samples[n].accel);
      const NavState s = predict(from.p, from.q, from.v, from.b, partial, options_.gravity_m_s2);
      refined.emplace_back(samples[n].time, Pose3<double>{s.p, s.q.normalized()});
    }
  }

  const std::lock_guard lock(mutex_);
  Window& w = *window_;
  // Write back by time (the window may have moved on while the worker solved).
  std::size_t written_until = 0;
  for (const Keyframe& s : snapshot) {
    for (std::size_t i = written_until; i < w.keyframes.size(); ++i) {
      if (w.keyframes[i].time == s.time) {
        Keyframe& k = w.keyframes[i];
        k.p = s.p;
        k.q = s.q.normalized();
        k.v = s.v;
        k.b = s.b;
        written_until = i + 1;
        break;
      }
    }
  }
  // Keyframes created during the solve: predict them again from their solved predecessor.
  for (std::size_t i = std::max<std::size_t>(written_until, 1); i < w.keyframes.size(); ++i) {
    const Keyframe& prev = w.keyframes[i - 1];
    Keyframe& k = w.keyframes[i];
    const NavState s = predict(prev.p, prev.q, prev.v, prev.b, *k.from_previous, options_.gravity_m_s2);
    k.p = s.p;
    k.q = s.q;
    k.v = s.v;
    k.b = prev.b;
  }
  for (const auto& [time, pose] : refined) {
    const std::optional<std::size_t> index = history_.segment_index(time);
    if (index && history_.control_points()[*index].time == time) {
      history_.mutable_control_points()[*index].pose = pose;
    }
  }
  if (last_imu_time_) {
    publish_locked(*last_imu_time_, w.last_gyro);
  }
  ++stats_.solves;
  stats_.last_solve_time_s = solve_time_s;
  stats_.last_solve_iterations = static_cast<int>(summary.iterations.size());
  solving_ = false;
  idle_cv_.notify_all();
}

void WheelInertialOdometry::worker_loop() {
  std::unique_lock lock(mutex_);
  while (true) {
    solver_cv_.wait(lock, [this] { return stop_ || solve_requested_; });
    if (stop_) {
      return;
    }
    solve_requested_ = false;
    solving_ = true;
    lock.unlock();
    solve_once();
    lock.lock();
  }
}

void WheelInertialOdometry::wait_for_solver() const {
  if (!options_.threaded_solver) {
    return;
  }
  std::unique_lock lock(mutex_);
  idle_cv_.wait(lock, [this] { return stop_ || (!solve_requested_ && !solving_); });
}

std::optional<OdometryState> WheelInertialOdometry::latest() const {
  const std::lock_guard lock(mutex_);
  return latest_;
}

std::optional<Rigid3d> WheelInertialOdometry::pose_at(Time time) const {
  const std::lock_guard lock(mutex_);
  const std::optional<Pose3<double>> pose = history_.pose_at(time);
  if (!pose) {
    return std::nullopt;
  }
  return Rigid3d(pose->translation, pose->rotation) * options_.tracks.T_base_imu.inverse();
}

std::optional<Rigid3d> WheelInertialOdometry::relative_pose(Time from, Time to) const {
  const std::optional<Rigid3d> a = pose_at(from);
  const std::optional<Rigid3d> b = pose_at(to);
  if (!a || !b) {
    return std::nullopt;
  }
  return a->inverse() * *b;
}

WheelInertialOdometryStats WheelInertialOdometry::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace cairn::estimation
