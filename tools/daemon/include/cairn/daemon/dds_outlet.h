#pragma once
// The DDS outlet: two threads that publish cairnd's state as ROS 2-compatible topics on Cyclone DDS
// (dds.md §3: DDS names rt/<ros name>, types <pkg>::msg::dds_::<Name>_, XCDR1) and answer operator
// commands. Pipeline threads never wait for them: they hand their newest value over through a
// LatestValueMailbox (copy into a preallocated slot, one atomic exchange, one futex wake; /odom, which is
// reliable at IMU rate, through a preallocated SPSC ring of >= 256 so none is replaced) and return; the
// outlet threads serialise from those slots (the samples' sequences point at them: no second copy) and
// are the only threads that can wait on a slow subscriber (at most QosSettings::max_blocking per write).
// The outlet thread takes the small samples (/odom, /tf, /imu, /odom/lidar, /path, status, commands), the
// clouds thread the bulk ones (/points, /map/points, /map, cameras), so a small sample never queues
// behind a multi-MB write. With dds.handover_spin_us the outlet thread learns the period of the /odom
// hand-overs (periodic_arrival_predictor.h) and polls around each predicted one instead of sleeping on
// the futex.
// With dds.shared_memory the participant gets Cyclone's SharedMemory when a SharedMemorySupervisor
// (shared_memory_supervisor.h) finds or starts a ready RouDi; otherwise UDP only.
//
// Topics (ROS names; QoS):
//   /tf_static          tf2_msgs/TFMessage        RELIABLE, TRANSIENT_LOCAL, depth 1: base_frame -> each
//                                                 source's frame (the source name), from the profile mounts
//   /points             sensor_msgs/PointCloud2   BEST_EFFORT depth 5: each sweep, sensor frame (with
//                                                 odometry: motion-compensated, base frame at the sweep
//                                                 end), layout in point_cloud2_layout.h
//   /map/points         sensor_msgs/PointCloud2   RELIABLE, TRANSIENT_LOCAL, depth 1: voxel map, frame "map"
//   /map                nav_msgs/OccupancyGrid    RELIABLE, TRANSIENT_LOCAL, depth 1: with /map/points (same
//                                                 period), the 2D slice of the voxel map
//                                                 (mapping/occupancy_slice.h; bands from the profile's
//                                                 mapping.slice_* keys); dds.occupancy_grid false: off
//   /odom               nav_msgs/Odometry         RELIABLE depth 10: the wheel-inertial odometry at IMU rate
//                                                 (publish_odometry), frame "odom", child base_frame
//   /tf                 tf2_msgs/TFMessage        RELIABLE depth 100, with every /odom sample: map -> odom
//                                                 (the newest lidar correction; identity before the first)
//                                                 and odom -> base_frame
//   /odom/lidar         nav_msgs/Odometry         RELIABLE depth 10: each registered sweep's pose, frame
//                                                 "map", child base_frame (on_lidar_pose)
//   /path               nav_msgs/Path             RELIABLE, TRANSIENT_LOCAL depth 1: every lidar pose so far,
//                                                 frame "map", at most every odometry.path_period_s (the
//                                                 oldest half is thinned out past 10 000 poses)
//   /imu                sensor_msgs/Imu           BEST_EFFORT depth 5 (publish_imu)
//   /cairn/status       cairn_msgs/Status         RELIABLE depth 10, every DdsOptions::status_period_s
//   /cairn/command      cairn_msgs/Command        subscribed, RELIABLE depth 10
//   /cairn/command_ack  cairn_msgs/CommandAck     RELIABLE depth 10, one per command received
//   /camera/<source>/compressed  sensor_msgs/CompressedImage  BEST_EFFORT depth 5, one per v4l2_camera
//                       source (DdsOptions::cameras), at most camera_max_rate_hz, frame_id = the source
//                       name; format "jpeg" (MJPG bytes exactly as recorded) or "png" (YUYV as rgb8).
//                       The camera stage (camera_stage.h) converts only frames camera_frame_slot() takes.
//
// Commands: SET_MODE (manual | explore | return_home | idle | hold) and PAUSE/RESUME are accepted and
// change the operator state reported in Status; GOTO_WAYPOINT, SET_SEGMENT_PRIORITY and SET_COVERAGE are
// acknowledged UNSUPPORTED with a reason until the exploration issue executes them.
//
// With a log path, every published sample's key fields (and CRC-32 of bulk data) are appended as one JSON
// line, so tests can compare what a subscriber received with what was sent.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/daemon/cloud_observer.h"
#include "cairn/daemon/compressed_image.h"
#include "cairn/daemon/health_monitor.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage_metrics.h"

namespace cairn::daemon {

struct OdometrySample {
  Time stamp;
  Rigid3d T_odom_base;
  Eigen::Vector3d linear_velocity_m_s = Eigen::Vector3d::Zero();    // base frame
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // base frame
  std::array<double, 36> pose_covariance{};
  std::array<double, 36> twist_covariance{};
};

struct LidarPoseSample {
  Time stamp;
  Rigid3d T_map_base;
  std::optional<Rigid3d> T_map_odom;
};

struct DdsOutletStats {
  std::uint64_t sweeps_published = 0;
  std::uint64_t sweeps_offered = 0;
  std::uint64_t maps_published = 0;
  std::uint64_t status_published = 0;
  std::uint64_t odometry_published = 0;
  std::uint64_t tf_published = 0;
  std::uint64_t lidar_odometry_published = 0;
  std::uint64_t paths_published = 0;
  std::uint64_t grids_published = 0;
  std::uint64_t imu_published = 0;
  std::uint64_t commands_received = 0;
  std::uint64_t acks_published = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t camera_frames_published = 0;  // all cameras
  // dds.handover_spin_us: windows the outlet thread spent polling, and hand-overs it found while polling
  // (no futex wake-up on either side).
  std::uint64_t polling_windows = 0;
  std::uint64_t polled_handovers = 0;
  std::uint64_t odometry_dropped = 0;  // /odom states not queued: the outlet thread was >= 256 behind
  std::uint64_t velocity_commands = 0;          // rt/cmd_vel setpoints handed to the drive
  std::uint64_t velocity_commands_ignored = 0;  // rt/cmd_vel while paused, not in manual mode, or no drive
};

class TrackDrive;

class DdsOutlet final : public CloudObserver, public CameraImageSink {
 public:
  // Creates the participant, topics and endpoints and publishes rt/tf_static; throws std::runtime_error
  // (start-up). `log_path` empty: no sample log.
  DdsOutlet(const RobotProfile& profile, std::filesystem::path log_path);
  ~DdsOutlet() override;  // stops the thread if still running
  DdsOutlet(const DdsOutlet&) = delete;
  DdsOutlet& operator=(const DdsOutlet&) = delete;

  // Before start(): rt/cmd_vel setpoints go to `drive` (with dds.velocity_commands), and PAUSE or a
  // mode other than manual holds it at zero.
  void set_track_drive(TrackDrive* drive);

  void start();
  // Publishes what is still in the mailboxes, then stops and joins the thread.
  void stop();

  // CloudObserver (mapping thread).
  void on_sweep(const PointCloud& sweep) override;
  bool map_wanted(Time now) override;
  void on_map(const mapping::VoxelPointCloudAccumulator& map, Time stamp) override;
  void on_lidar_pose(Time stamp, const Rigid3d& T_map_base, const std::optional<Rigid3d>& T_map_odom) override;

  // One producer thread each; never block.
  void offer_status(const HealthSnapshot& snapshot);  // supervisor thread
  void publish_odometry(const OdometrySample& sample);
  // `host_time`: the stage's mapping of the sample to host time; without it the device or receive time.
  void publish_imu(const ImuSample& sample, const std::string& frame_id, std::optional<Time> host_time = {});

  // The camera index of a v4l2_camera source for the CameraImageSink calls, or nullopt when its
  // images are not published (dds.cameras false, or not a camera).
  std::optional<std::size_t> camera_index(const std::string& source_name) const;
  // CameraImageSink (one camera stage thread per index).
  CompressedImageFrame* camera_frame_slot(std::size_t camera, Time now) override;
  void publish_camera_frame(std::size_t camera) override;

  StageMetrics& metrics();         // the outlet thread (small samples, status, commands)
  StageMetrics& clouds_metrics();  // its bulk thread (clouds, grid, camera images)
  DdsOutletStats stats() const;

  struct Impl;  // the DDS entities and mailboxes (dds_outlet.cc)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
