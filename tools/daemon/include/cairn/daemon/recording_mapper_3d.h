#pragma once
// Offline 3D mapping of a raw recording (issue 6 item 6): reads an MCAP recording made with a robot
// profile (RawRecordingWriter layout: one channel per raw stream, log time = receive time), decodes
//  - the lidar source with an actuated mount (Velodyne packets → ActuatedSweepAssembler; packet time
//    from the device counter through a DeviceClockModel, as VelodyneStage does), its angle as in
//    VelodyneStage: constant_speed θ = 2π·nominal_rate_hz·(t − t₀) from the first data packet, or
//    gpio_index_pulse: the GPIO edge records of `index_source` (drivers/gpio/gpio_edge_record.h) of the
//    source's `gpio.edge` direction, each edge time θ = 0 in the ActuatorAngleModel, in file order,
//  - the Xsens IMU (Xbus frames → MTData2 → ImuSample at its receive time),
//  - the CANopen track encoders (CAN wire frames → TrackEncoderSample),
// in file order (the recording's receive-time order), and runs WheelInertialOdometry (no solver
// thread, so the result is deterministic) and LidarInertialOdometry with the WIO pose as its
// odometry function. A sweep is registered once the WIO has IMU data up to the sweep's end (or at the
// end of the recording).
//
// Outputs: one T_local_base per sweep end; optionally T_local_base at every IMU sample time from the
// LIO's continuous trajectory (pose_at, after the sweep covering it was registered); optionally the
// merged map: every registered sweep, each point placed by the LIO trajectory at its own time, into a
// VoxelPointCloudAccumulator (the profile's mapping.voxel_size_m / max_points) written as map.ply, and
// its 2D slice (mapping/occupancy_slice.h, the profile's mapping.slice_* keys) as occupancy.png +
// occupancy.yaml (occupancy_image.h).
//
// Back-end: with back_end set (made by the caller: new, GlobalSlam3d::from_state or ::load), or else
// with loop_closure set (then made here, lockstep: reproducible), every registered sweep also goes to
// a GlobalSlam3d with the submaps it was inserted into, except the sweeps stamped at or before the
// last of the back-end's trajectory_stamps() at the start (a continued map: the loaded state already
// holds them; the LIO still runs over them, so its state is the one of an uninterrupted run). The
// outputs are then in its optimised world frame after a final GlobalSlam3d::finish(): sweep poses =
// its whole trajectory (a continued map: the loaded sweeps first, then the new ones; localisation: this
// recording's), IMU-rate poses moved by the correction of the sweep that covers them, and the map
// assembled from chunks of consecutive sweeps (mapping/chunked_point_cloud_map.h) placed by their
// optimised first sweep. A skipped sweep is placed by the loaded sweep with its stamp; without one,
// its IMU-rate poses and map chunk are left out (counted in unplaced_imu_rate_poses). The caller's
// back-end then holds the finished graph (e.g. for GlobalSlam3d::save).
//
// Not supported yet (Error): profiles whose lidar has no actuated mount or whose angle_source is
// can_encoder (CAN encoder angles are not replayed here), and Ouster lidars.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>

#include "cairn/core/result.h"
#include "cairn/daemon/profile.h"
#include "cairn/estimation/lidar_inertial_odometry.h"
#include "cairn/estimation/wheel_inertial_odometry.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"

namespace cairn::daemon {

struct RecordingMapper3dOptions {
  estimation::LidarInertialOdometryOptions lio;  // continuous_time is overridden by `discrete`
  estimation::WheelInertialOdometryOptions wio;  // T_base_imu is taken from the profile's IMU mount
  bool discrete = false;                         // one pose per sweep (LIO ablation)
  std::optional<double> duration_limit_s;        // stop this long after the first message
  bool poses_at_imu_rate = true;                 // also fill RecordingMapper3dResult::imu_rate_poses
  bool wheel_inertial_poses = false;             // also fill RecordingMapper3dResult::wheel_inertial_poses
  std::filesystem::path map_dir;                 // empty: no map; else writes <map_dir>/map.ply
  std::optional<mapping::GlobalSlam3dOptions> loop_closure;  // nullopt (and no back_end): odometry only
  mapping::GlobalSlam3d* back_end = nullptr;     // not owned, outlives the call; set: used instead of loop_closure
};

// The defaults used by `cairn map` for a profile: the profile's `odometry` section as cairnd reads it
// (sweep_odometry_options: T_base_imu from the first xsens_mti source), threaded_solver = false, and
// loop closure (lockstep) when the profile's loop_closure.enabled is set.
RecordingMapper3dOptions default_recording_mapper_3d_options(const RobotProfile& profile);

struct RecordingMapper3dResult {
  mapping::Trajectory3d sweep_poses;      // T_local_base at each sweep end
  mapping::Trajectory3d imu_rate_poses;   // T_local_base at IMU sample times once the WIO is initialised
  // T_odom_base of the wheel-inertial odometry alone at IMU sample times (with wheel_inertial_poses), the
  // baseline the lidar-inertial odometry corrects.
  mapping::Trajectory3d wheel_inertial_poses;
  std::size_t sweeps = 0;
  std::size_t registered_sweeps = 0;
  std::uint64_t lidar_packets = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t track_samples = 0;
  std::uint64_t index_pulses = 0;         // gpio_index_pulse: edges the angle model accepted
  std::uint64_t index_pulses_rejected = 0;  // ... and rejected (bounce, off-period, out of order)
  std::uint64_t decode_errors = 0;        // lidar packets, Xbus frames, CAN frames and GPIO records rejected
  std::size_t map_points = 0;             // voxels in map.ply
  std::array<std::uint32_t, 2> slice_cells{0, 0};  // width, height of occupancy.png (0: none written)
  double recording_duration_s = 0.0;      // first to last message used
  double wall_time_s = 0.0;
  double solve_time_s = 0.0;              // sum of the LIO solve times
  std::optional<mapping::GlobalSlam3dStatistics> loop_closure;  // with a back-end
  std::size_t skipped_sweeps = 0;         // not given to the back-end: the loaded state holds them
  std::size_t unplaced_imu_rate_poses = 0;  // left out: in a skipped sweep without a loaded one of its stamp
};

// Error when the file is no readable MCAP, the profile lacks a supported lidar, an IMU or the tracks
// (or the gpio_index_pulse index source), the recording has none of their channels, or the back-end's
// trajectory after finish() does not hold one pose per sweep it was given (after the loaded ones).
Result<RecordingMapper3dResult> map_recording_3d(const std::filesystem::path& recording, const RobotProfile& profile,
                                                 const RecordingMapper3dOptions& options);

}  // namespace cairn::daemon
