#pragma once
// The odometry of one robot as cairnd and `cairn map` run it (issue 6 item 6): wheel-inertial odometry
// fed with IMU and track encoder samples, and lidar-inertial odometry registering each sweep with the
// wheel-inertial pose as its odometry function.
//
// A sweep is queued and registered once the wheel-inertial odometry has IMU data up to the sweep's end
// (its relative-pose terms need the motion over the whole sweep), or unconditionally when more than
// `max_pending_sweeps` wait (the IMU stalled) or when the caller forces it (end of stream, lockstep
// replay where the caller guarantees every earlier IMU sample was added).
//
// Registered sweeps come back motion-compensated: every point placed by the lidar-inertial trajectory
// at its own time and expressed in the base frame at the sweep end. A forced sweep may end after the
// newest IMU sample; up to kOdometryExtrapolationS the wheel-inertial state's own twist carries the
// prediction on (not the lidar trajectory's last segment: the robot may have just stopped).
//
// Threading: add_imu() and add_track_encoders() on one thread (the measurement thread), queue_sweep(),
// register_ready() and lidar_pose_at() on another (the mapping thread); latest(), pose_at(),
// needs_registration_at(), wait_until_registered_through() and stats() from any thread.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/measurements.h"
#include "cairn/core/point_cloud.h"
#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/daemon/profile.h"
#include "cairn/estimation/lidar_inertial_odometry.h"
#include "cairn/estimation/wheel_inertial_odometry.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "cairn/mapping/tsdf3d/organized_scan_normals.h"

namespace cairn::daemon {

struct SweepOdometryOptions {
  estimation::LidarInertialOdometryOptions lio;
  estimation::WheelInertialOdometryOptions wio;  // tracks.T_base_imu: the IMU mount
  bool discrete = false;                         // one pose per sweep (LIO ablation)
  std::size_t max_pending_sweeps = 3;            // register anyway when the IMU lags this far
  std::string base_frame = "base_link";          // frame_id of the compensated sweeps
};

// The profile's `odometry` section as options, with T_base_imu from the IMU source's mount (cairnd and
// `cairn map` both start from it).
SweepOdometryOptions sweep_odometry_options(const RobotProfile& profile, const SourceOptions& imu);
// The profile's `loop_closure` section as GlobalSlam3d options (cairnd and `cairn map`).
mapping::GlobalSlam3dOptions global_slam_3d_options(const LoopClosureOptions& loop_closure);
// Localisation without an initial pose (cairnd and `cairn map`): the global search places the start.
void search_globally_for_the_start(mapping::GlobalSlam3dOptions& options);
// Where the lidar's rays start in the base frame: its mount, or for an actuated mount the sensor's
// position at θ = 0 (it stays within the actuator's radius of it).
Eigen::Vector3d lidar_origin_in_base(const SourceOptions& lidar);

// One registered sweep, valid during the register_ready() callback.
struct RegisteredSweep {
  estimation::LidarOdometryResult result;  // result.T_local_base at result.time (the sweep end)
  Time start_time;
  const PointCloud& compensated;           // base frame at the sweep end; intensities and rings kept
  // result.inserted_into: the submaps the sweep went into (GlobalSlam3d::add_sweep).
  // T_local_odom: the lidar-inertial frame ("map") from the wheel-inertial frame ("odom") at the sweep
  // end, the correction a ROS map -> odom transform carries; nullopt when the WIO had no pose then.
  std::optional<Rigid3d> T_local_odom;
};

struct SweepOdometryStats {
  std::uint64_t sweeps_queued = 0;
  std::uint64_t sweeps_registered = 0;   // LIO matched them (not the first, not too few valid points)
  std::uint64_t sweeps_rejected = 0;     // add_sweep() returned an error (e.g. out of order)
  std::uint64_t sweeps_before_odometry = 0;  // dropped: ended before the wheel-inertial odometry's first pose
  std::uint64_t sweeps_forced = 0;       // registered before the IMU covered their end
  double solve_time_s = 0.0;             // sum of the LIO solve times
  double last_solve_time_s = 0.0;
};

class SweepOdometry {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit SweepOdometry(const SweepOdometryOptions& options);

  // Measurement thread. False when the sample was rejected (out of order, non-finite).
  bool add_imu(const ImuSample& sample);
  bool add_track_encoders(const TrackEncoderSample& sample);

  // Mapping thread. `cloud`: points at their own times, placed in the base frame by `T_base_sensor`
  // while they are copied (a static mount's pose; identity for an actuated mount's sweep, which the
  // assembler already gives in the base frame). A cloud with fewer than two distinct times is ignored.
  void queue_sweep(const PointCloud& cloud, const Rigid3d& T_base_sensor, const Eigen::Vector3d& sensor_origin_in_base);
  // Registers the queued sweeps that are ready (all of them with `force`), oldest first, calling
  // `on_registered` for each. Returns how many left the queue (registered, rejected, or dropped before the
  // odometry's first pose).
  std::size_t register_ready(bool force, const std::function<void(const RegisteredSweep&)>& on_registered);
  std::size_t pending() const { return pending_.size(); }
  // T_local_base from the lidar-inertial trajectory (the last few sweeps); nullopt outside it.
  std::optional<Rigid3d> lidar_pose_at(Time time) const { return lio_.pose_at(time); }

  // Any thread: whether an IMU sample at `time` makes a queued sweep ready (wake the mapping thread).
  bool needs_registration_at(Time time) const {
    const std::int64_t end = earliest_pending_end_ns_.load(std::memory_order_acquire);
    return end != kNothingPending && time.ns() >= end;
  }
  // Any thread: waits until no queued sweep ends at or before `time` (the mapping thread registered
  // them), at most `timeout`; false on timeout. Lockstep replay: the measurement thread waits here after
  // the IMU sample that made a sweep ready, so a drained pipeline includes that registration.
  bool wait_until_registered_through(Time time, Duration timeout) const;
  std::optional<estimation::OdometryState> latest() const { return wio_.latest(); }
  std::optional<Rigid3d> pose_at(Time time) const { return wio_.pose_at(time); }
  estimation::WheelInertialOdometryStats wheel_inertial_stats() const { return wio_.stats(); }
  SweepOdometryStats stats() const;

  const estimation::LidarInertialOdometry& lidar_inertial() const { return lio_; }

 private:
  struct PendingSweep {
    PointCloud cloud;
    Time end;
    Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
  };
  static constexpr std::int64_t kNothingPending = INT64_MAX;
  void register_front(bool forced, const std::function<void(const RegisteredSweep&)>& on_registered);
  void compensate(const PendingSweep& sweep, const Rigid3d& T_local_end);
  void update_earliest_pending_end();
  // The lidar odometry's odometry function: the wheel-inertial pose, carried on with the newest state's
  // twist for at most kOdometryExtrapolationS past the newest IMU sample (a forced sweep ends there).
  std::optional<Rigid3d> odometry_pose_at(Time time) const;
  static constexpr double kOdometryExtrapolationS = 0.25;

  SweepOdometryOptions options_;
  estimation::WheelInertialOdometry wio_;
  estimation::LidarInertialOdometry lio_;
  std::deque<PendingSweep> pending_;
  std::vector<PendingSweep> spare_;  // recycled clouds: no allocation per sweep after warm-up
  PointCloud compensated_;
  mapping::RingScanNormalEstimator normal_estimator_;  // Euclidean update only
  std::vector<Eigen::Vector3d> normals_;
  std::atomic<std::int64_t> earliest_pending_end_ns_{kNothingPending};
  mutable std::mutex registered_mutex_;  // only for wait_until_registered_through()
  mutable std::condition_variable registered_cv_;
  std::atomic<std::uint64_t> sweeps_queued_{0}, sweeps_registered_{0}, sweeps_rejected_{0}, sweeps_forced_{0},
      sweeps_before_odometry_{0};
  std::atomic<double> solve_time_s_{0.0}, last_solve_time_s_{0.0};
};

}  // namespace cairn::daemon
