#include "cairn/daemon/sweep_odometry.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/estimation/so3.h"

namespace cairn::daemon {
namespace {

// Compensated points share the pose of their 2 ms bucket: one trajectory lookup per bucket instead of
// one per point, at most ~2 mm of error at 1 m/s.
constexpr std::int64_t kPoseBucketNs = 2'000'000;

estimation::LidarInertialOdometryOptions lio_options(const SweepOdometryOptions& o) {
  estimation::LidarInertialOdometryOptions l = o.lio;
  l.continuous_time = !o.discrete;
  return l;
}

}  // namespace

SweepOdometryOptions sweep_odometry_options(const RobotProfile& profile, const SourceOptions& imu) {
  SweepOdometryOptions o;
  o.discrete = !profile.odometry.continuous_time;
  o.lio.control_points_per_sweep = profile.odometry.control_points_per_sweep;
  o.lio.odometry_shaped_output = profile.odometry.odometry_shaped_poses;
  o.lio.odometry_translation_weight = profile.odometry.odometry_translation_weight;
  o.lio.odometry_rotation_weight = profile.odometry.odometry_rotation_weight;
  o.lio.gravity_weight = profile.odometry.gravity_weight;
  o.lio.submaps.map.finest_max_range_m = profile.odometry.submap_fine_max_range_m;
  o.lio.submaps.insertions_per_submap = static_cast<std::size_t>(profile.odometry.submap_insertions);
  o.lio.submaps.map.levels = profile.odometry.tsdf_levels;
  o.lio.registration_voxel_m = profile.odometry.registration_voxel_m;
  o.lio.max_registration_points = static_cast<std::size_t>(profile.odometry.max_registration_points);
  o.lio.insertion_voxel_m = profile.odometry.insertion_voxel_m;
  o.lio.max_iterations = profile.odometry.max_iterations;
  o.lio.probability_matching = profile.odometry.probability_matching;
  o.lio.submaps.inserter.update_rule = profile.odometry.euclidean_update ? mapping::TsdfUpdateRule::kApproximateEuclidean
                                                                         : mapping::TsdfUpdateRule::kProjective;
  o.wio.tracks.T_base_imu = imu.T_base_sensor;
  o.base_frame = profile.base_frame;
  return o;
}

mapping::GlobalSlam3dOptions global_slam_3d_options(const LoopClosureOptions& l) {
  mapping::GlobalSlam3dOptions o;
  o.search_pool.num_threads = l.search_threads;
  o.matcher.map_level = l.search_level;
  o.max_constraint_distance_m = l.max_constraint_distance_m;
  o.matcher.linear_search_window_xy_m = l.search_window_xy_m;
  o.matcher.linear_search_window_z_m = l.search_window_z_m;
  o.matcher.angular_search_window_deg = l.search_window_yaw_deg;
  o.matcher.max_mean_abs_tsdf_m = l.max_mean_abs_tsdf_m;
  o.matcher.min_overlap_fraction = l.min_overlap_fraction;
  o.matcher.max_verified_rms_m = l.max_verified_rms_m;
  o.matcher.min_verified_fraction = l.min_verified_fraction;
  o.pose_graph.huber_scale = l.huber_scale;
  o.optimize_every_n_sweeps = static_cast<std::size_t>(l.optimize_every_n_sweeps);
  o.global_search_after_rejections = static_cast<std::size_t>(l.global_search_after_rejections);
  // A map-wide search meets more look-alikes than a windowed one, so its matches must score at most half
  // the windowed threshold (sim course: true placements 0.13-0.16 against 0.8), which also prunes most of
  // the search; yaw in 1 deg steps (the automatic step of 100 m beams is ~0.2 deg). Used only by global
  // searches (a lost robot, or an unknown start).
  o.global_max_mean_abs_tsdf_m = 0.5 * o.matcher.max_mean_abs_tsdf_m;
  o.global_angular_step_deg = 1.0;
  return o;
}

void search_globally_for_the_start(mapping::GlobalSlam3dOptions& o) { o.unknown_initial_pose = true; }

Eigen::Vector3d lidar_origin_in_base(const SourceOptions& lidar) {
  if (!lidar.actuated_mount) return lidar.T_base_sensor.translation();
  return drivers::ActuatedSweepAssembler::base_from_sensor(lidar.actuated_mount->T_base_actuator, lidar.T_base_sensor,
                                                           0.0)
      .translation();
}

SweepOdometry::SweepOdometry(const SweepOdometryOptions& options)
    : options_(options), wio_(options.wio), lio_(lio_options(options), [this](Time t) { return odometry_pose_at(t); }) {}

std::optional<Rigid3d> SweepOdometry::odometry_pose_at(Time time) const {
  if (std::optional<Rigid3d> pose = wio_.pose_at(time)) return pose;
  const std::optional<estimation::OdometryState> latest = wio_.latest();
  if (!latest || time < latest->time) return std::nullopt;
  const double dt = (time - latest->time).to_seconds();
  if (dt > kOdometryExtrapolationS) return std::nullopt;
  const Eigen::Quaterniond turn = estimation::so3::exp_quaternion(Eigen::Vector3d(latest->angular_velocity_base_rad_s * dt));
  return Rigid3d(latest->T_odom_base.translation() + latest->linear_velocity_odom_m_s * dt,
                 (latest->T_odom_base.rotation() * turn).normalized());
}

bool SweepOdometry::add_imu(const ImuSample& sample) { return wio_.add_imu(sample).ok(); }

bool SweepOdometry::add_track_encoders(const TrackEncoderSample& sample) {
  return wio_.add_track_encoders(sample).ok();
}

void SweepOdometry::queue_sweep(const PointCloud& cloud, const Rigid3d& T_base_sensor,
                                const Eigen::Vector3d& sensor_origin_in_base) {
  if (cloud.size() == 0) return;
  const auto& offsets = cloud.time_offsets_ns();
  const auto [first, last] = std::minmax_element(offsets.begin(), offsets.end());
  if (*last <= 0 || *last == *first) return;  // a single instant: nothing to register over
  PendingSweep s;
  if (!spare_.empty()) {
    s = std::move(spare_.back());
    spare_.pop_back();
  }
  s.cloud.clear();
  s.cloud.reserve(cloud.size());
  s.cloud.frame_time = cloud.frame_time;
  s.cloud.frame_id = cloud.frame_id;
  const Eigen::Matrix3f R = T_base_sensor.rotation().toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_base_sensor.translation().cast<float>();
  const auto& pos = cloud.positions();
  const auto& in = cloud.intensities();
  const auto& ring = cloud.rings();
  for (std::size_t i = 0; i < cloud.size(); ++i) s.cloud.push_back(R * pos[i] + t, offsets[i], in[i], ring[i]);
  s.end = cloud.frame_time + Duration::nanoseconds(*last);
  s.sensor_origin = sensor_origin_in_base;
  pending_.push_back(std::move(s));
  sweeps_queued_.fetch_add(1, std::memory_order_relaxed);
  update_earliest_pending_end();
}

std::size_t SweepOdometry::register_ready(bool force,
                                          const std::function<void(const RegisteredSweep&)>& on_registered) {
  std::size_t registered = 0;
  while (!pending_.empty()) {
    const std::optional<estimation::OdometryState> latest = wio_.latest();
    const bool covered = latest && latest->time >= pending_.front().end;
    if (!force && !covered && pending_.size() <= options_.max_pending_sweeps) break;
    register_front(!covered, on_registered);
    ++registered;
  }
  update_earliest_pending_end();
  return registered;
}

void SweepOdometry::register_front(bool forced, const std::function<void(const RegisteredSweep&)>& on_registered) {
  PendingSweep s = std::move(pending_.front());
  pending_.pop_front();
  if (!lio_.started() && !odometry_pose_at(s.end)) {
    // The wheel-inertial odometry is not initialised yet (it needs a quiet IMU) or lags too far behind
    // the sweep's end: nothing to place the first sweep with.
    sweeps_before_odometry_.fetch_add(1, std::memory_order_relaxed);
    spare_.push_back(std::move(s));
    return;
  }
  if (forced) sweeps_forced_.fetch_add(1, std::memory_order_relaxed);
  estimation::LidarSweepInput in;
  in.start_time = s.cloud.frame_time;
  in.end_time = s.end;
  in.points_in_base = s.cloud.positions();
  in.time_offsets_ns = s.cloud.time_offsets_ns();
  in.sensor_origin_in_base = s.sensor_origin;
  if (options_.lio.submaps.inserter.update_rule == mapping::TsdfUpdateRule::kApproximateEuclidean) {
    normal_estimator_.estimate(s.cloud.positions(), s.cloud.rings(), s.cloud.time_offsets_ns(), normals_);
    in.normals_in_base = normals_;
  }
  const Result<estimation::LidarOdometryResult> r = lio_.add_sweep(in);
  // Finished submaps reach the pose graph through r->inserted_into; the LIO's own list is not kept.
  (void)lio_.take_finished_submaps();
  if (!r) {
    sweeps_rejected_.fetch_add(1, std::memory_order_relaxed);
  } else {
    if (r->registered) sweeps_registered_.fetch_add(1, std::memory_order_relaxed);
    solve_time_s_.store(solve_time_s_.load(std::memory_order_relaxed) + r->solve_time_s, std::memory_order_relaxed);
    last_solve_time_s_.store(r->solve_time_s, std::memory_order_relaxed);
    compensate(s, r->T_local_base);
    std::optional<Rigid3d> T_local_odom;
    if (const std::optional<Rigid3d> T_odom_base = wio_.pose_at(r->time)) {
      T_local_odom = r->T_local_base * T_odom_base->inverse();
    }
    on_registered(RegisteredSweep{*r, s.cloud.frame_time, compensated_, T_local_odom});
  }
  spare_.push_back(std::move(s));
}

void SweepOdometry::compensate(const PendingSweep& s, const Rigid3d& T_local_end) {
  const Rigid3d T_end_local = T_local_end.inverse();
  const auto& pos = s.cloud.positions();
  const auto& offsets = s.cloud.time_offsets_ns();
  const auto& in = s.cloud.intensities();
  const auto& ring = s.cloud.rings();
  const std::int64_t end_offset = (s.end - s.cloud.frame_time).ns();
  compensated_.clear();
  compensated_.reserve(pos.size());
  compensated_.frame_time = s.end;
  compensated_.frame_id = options_.base_frame;
  std::int64_t bucket = INT64_MIN;
  Rigid3d T_end_point;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const std::int64_t b = offsets[i] / kPoseBucketNs;
    if (b != bucket) {
      bucket = b;
      const auto pose = lio_.pose_at(s.cloud.frame_time + Duration::nanoseconds(b * kPoseBucketNs));
      T_end_point = pose ? T_end_local * *pose : Rigid3d();
    }
    // Offsets become relative to the sweep end (negative), the frame the points are now in.
    compensated_.push_back(T_end_point * pos[i], offsets[i] - end_offset, in[i], ring[i]);
  }
}

void SweepOdometry::update_earliest_pending_end() {
  const std::int64_t end = pending_.empty() ? kNothingPending : pending_.front().end.ns();
  if (earliest_pending_end_ns_.exchange(end, std::memory_order_acq_rel) == end) return;
  { const std::lock_guard<std::mutex> lock(registered_mutex_); }  // a waiter is either asleep or sees `end`
  registered_cv_.notify_all();
}

bool SweepOdometry::wait_until_registered_through(Time time, Duration timeout) const {
  std::unique_lock<std::mutex> lock(registered_mutex_);
  return registered_cv_.wait_for(lock, std::chrono::nanoseconds(timeout.ns()),
                                 [this, time] { return !needs_registration_at(time); });
}

SweepOdometryStats SweepOdometry::stats() const {
  SweepOdometryStats s;
  s.sweeps_queued = sweeps_queued_.load(std::memory_order_relaxed);
  s.sweeps_registered = sweeps_registered_.load(std::memory_order_relaxed);
  s.sweeps_rejected = sweeps_rejected_.load(std::memory_order_relaxed);
  s.sweeps_forced = sweeps_forced_.load(std::memory_order_relaxed);
  s.sweeps_before_odometry = sweeps_before_odometry_.load(std::memory_order_relaxed);
  s.solve_time_s = solve_time_s_.load(std::memory_order_relaxed);
  s.last_solve_time_s = last_solve_time_s_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace cairn::daemon
