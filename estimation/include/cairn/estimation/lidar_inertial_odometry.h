#pragma once
// Lidar-inertial odometry on multi-resolution TSDF submaps (thesis 5.5, eq. 5.12). Each sweep is
// registered by moving the control points of a continuous-time trajectory (linear position, slerp
// rotation between timestamped SE(3) control points): every point is placed at its own time, its
// squared TSDF value on the finest valid level of the matching submap is one residual, and relative
// pose terms tie consecutive control points to the wheel-inertial odometry's motion
// (r = [p, Log(R)] of T_{i+1}^-1 T_i dT_odom, weighted per translation and rotation; the thesis uses
// roll-pitch-yaw angles, equal to first order). Relative terms alone let roll and pitch wander: a
// small pitch error, carried from submap to submap, becomes metres of height over a long drive. So an
// optional gravity term ties each free control point's "up" direction in the base frame to the
// wheel-inertial odometry's, whose tilt the accelerometer observes without drift
// (r = w_g (R_local_base^T u - R_odom_base^T e_z), about w_g times the tilt difference; yaw free). u is
// gravity's up in the local frame: e_z when the trajectory was seeded from the odometry function, else
// (the odometry was not ready at the first sweep) taken once from the first sweep start at which the
// odometry answers, from the estimate there. Solved with Ceres Levenberg-Marquardt and automatic differentiation.
// Then the sweep, motion-compensated, goes into the two active submaps.
//
// The first control point of a sweep is the previous sweep's last one, held fixed, so the trajectory
// is continuous. Ablation: `continuous_time = false` registers one pose per sweep instead (points
// de-skewed by the odometry prediction, then moved rigidly) — the discrete baseline. Ablation
// `probability_matching`: the point residuals come from occupancy probability grids built beside the
// TSDF, as Cartographer's 3D matcher does ((1 - P), trilinear here where Cartographer interpolates
// tricubically), on the two finest levels, each times its voxel size so that a voxel of misalignment
// weighs about what it does in the TSDF; the valid-point gate and the maps handed on stay the TSDF's.
//
// Frames: "local" is the odometry map frame of this estimator (the pose graph later corrects it);
// base is the robot body. The odometry function returns T_odom_base(t) of the wheel-inertial
// odometry (any fixed odom frame) or nullopt; without it a constant-velocity model predicts.
// Not thread-safe: one thread calls add_sweep().

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/estimation/continuous_trajectory.h"
#include "cairn/mapping/slam3d/active_submaps_3d.h"

namespace cairn::estimation {

struct LidarInertialOdometryOptions {
  bool continuous_time = true;                 // false: one pose per sweep (discrete ablation)
  // Ablation: register against occupancy probability grids kept beside the TSDF (Cartographer's
  // residual (1 - P) on its two finest levels, each scaled by its voxel size) instead of the TSDF.
  bool probability_matching = false;
  int control_points_per_sweep = 2;            // free control points per sweep (continuous mode), >= 1
  // pose_at() between control points follows the odometry's motion, anchored at both (true), or
  // interpolates linearly between them (false).
  bool odometry_shaped_output = true;
  double odometry_translation_weight = 20.0;   // 1/m on the relative-pose term
  double odometry_rotation_weight = 50.0;      // 1/rad (the thesis needed more rotation weight in forests)
  double gravity_weight = 0.0;                 // 1/rad on the tilt against the odometry's gravity; 0 = off
  double huber_scale_m = 0.1;                  // Huber loss on the TSDF residual; 0 = none
  int max_iterations = 12;
  double registration_voxel_m = 0.2;           // voxel filter for registration points
  std::size_t max_registration_points = 3000;  // then every k-th point
  double insertion_voxel_m = 0.05;             // voxel filter before insertion; 0 = insert every point
  double min_range_m = 0.5;                    // points closer to the sensor origin are ignored
  double min_valid_fraction = 0.1;             // fewer valid points at the prediction: keep the prediction
  int num_threads = 1;
  mapping::Submap3dOptions submaps;
};

// One sweep: points in the base frame, each at start_time + time_offsets_ns[i]. A tilted spinning
// lidar's sweep is already in the base frame through the actuated mount.
struct LidarSweepInput {
  Time start_time;
  Time end_time;  // > start_time; usually the last point's time
  std::span<const Eigen::Vector3f> points_in_base;
  std::span<const std::int64_t> time_offsets_ns;
  Eigen::Vector3d sensor_origin_in_base = Eigen::Vector3d::Zero();
  std::span<const Eigen::Vector3d> normals_in_base;  // empty, or one per point (Euclidean update)
};

struct LidarOdometryResult {
  Time time;                 // the sweep's end time
  Rigid3d T_local_base;      // at `time`
  bool registered = false;   // false for the first sweep (nothing to match) or too few valid points
  std::size_t registration_points = 0;
  std::size_t valid_points = 0;
  std::size_t inserted_points = 0;
  std::size_t submaps_finished = 0;
  // The submaps the sweep went into (the active ones, including any it finished), for the pose graph.
  std::vector<std::shared_ptr<const mapping::Submap3d>> inserted_into;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double solve_time_s = 0.0;
};

using OdometryPoseFunction = std::function<std::optional<Rigid3d>(Time)>;

class LidarInertialOdometry {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit LidarInertialOdometry(const LidarInertialOdometryOptions& options, OdometryPoseFunction odometry = {});
  ~LidarInertialOdometry();

  // Error for an empty sweep, mismatched spans, end_time <= start_time, a sweep ending before the
  // previous one ended, or a first sweep in which the odometry (if given) has no pose yet. If the
  // odometry's first pose falls inside the first sweep, the trajectory starts there and the points
  // before it are left out.
  Result<LidarOdometryResult> add_sweep(const LidarSweepInput& sweep);

  // T_local_base at `time` within the kept trajectory (the last few sweeps); nullopt outside.
  std::optional<Rigid3d> pose_at(Time time) const;
  // A sweep has been taken (the trajectory has begun).
  bool started() const { return !trajectory_.empty(); }

  const mapping::ActiveSubmaps3d& submaps() const { return *submaps_; }
  // Submaps finished since the last call (for the pose graph and the constraint search).
  std::vector<std::shared_ptr<const mapping::Submap3d>> take_finished_submaps();

 private:
  Rigid3d predict(Time time) const;
  std::optional<Rigid3d> odometry_shaped_pose_at(Time time) const;

  LidarInertialOdometryOptions options_;
  OdometryPoseFunction odometry_;
  ContinuousTrajectory<double> trajectory_;
  std::unique_ptr<mapping::ActiveSubmaps3d> submaps_;
  std::optional<Eigen::Vector3d> up_in_local_;  // u of the gravity term (see top); none yet
  std::vector<std::shared_ptr<const mapping::Submap3d>> finished_;
  // Scratch, reused across sweeps.
  std::vector<Eigen::Vector3d> ends_;
  std::vector<Eigen::Vector3d> origins_;
  std::vector<Eigen::Vector3d> normals_;
};

}  // namespace cairn::estimation
