#pragma once
// A robot profile: everything cairnd needs to know about one robot, loaded from
// config/profiles/<name>.yaml. Loading is strict (see cairn/core/config_reader.h): an unknown key, a
// wrong type, a missing required key or an out-of-range value throws ConfigError naming file:line:column
// and the expected form. Units are in the key names (_m, _s, _deg, _hz, _bytes).

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/measurements.h"
#include "cairn/core/transform.h"
#include "cairn/drivers/can/can_signal.h"
#include "cairn/drivers/can/track_command_encoder.h"
#include "cairn/drivers/can/track_encoder_config.h"
#include "cairn/drivers/can/track_motor_command.h"

namespace cairn::daemon {

// What is on the other end of a source; decides the decoder.
enum class DeviceKind {
  kVelodyneVlp16,
  kVelodyneVlp32c,
  kVelodyneHdl32e,
  kOuster,
  kXsensMti,
  kCanopenTrackEncoders,
  kTiMmwaveRadar,
  kV4l2Camera,
  kGpioIndexPulse,
  kCarmenLaserLog,    // 2D benchmark logs (replay only)
  kSafecastBgeigie,   // dosimeter: bGeigie log lines on a serial port (recorded; not decoded in cairnd yet)
};

enum class OverflowPolicy {
  kNeverDrop,   // producer keeps the element and raises an alarm; queue sized for seconds of data
  kDropOldest,  // producer evicts the oldest queued element and counts it
};

struct QueueOptions {
  std::uint32_t depth = 1024;  // elements; rounded up to a power of two by the queue
  OverflowPolicy overflow = OverflowPolicy::kDropOldest;
};

struct UdpStreamOptions {
  std::string name;        // "data", "position", "imu", ...; becomes the MCAP topic suffix
  std::uint16_t port = 0;  // local port to bind
};

struct UdpTransportOptions {
  std::string bind_address = "0.0.0.0";  // all addresses, as the sensors broadcast
  std::uint32_t receive_buffer_bytes = 4 * 1024 * 1024;
  std::uint32_t max_payload_bytes = 65507;
  std::vector<UdpStreamOptions> streams;
};

struct SerialTransportOptions {
  std::string device_path;  // /dev/ttyUSB0, a pty from the simulator, ...
  std::uint32_t baud_rate = 921600;
  std::uint32_t read_chunk_bytes = 4096;
};

// Exactly one of interface (SocketCAN) and candump_stream (a `candump -L` line stream read from a
// FIFO, pty or character device); both deliver the same wire frames to the decoder.
struct CanTransportOptions {
  std::string interface_name;       // can.interface: can0, vcan0; empty with candump_stream
  std::string candump_stream_path;  // can.candump_stream: /run/cairn/tracks.candump; empty with interface
  bool fd_frames = false;

  bool is_candump_stream() const { return !candump_stream_path.empty(); }
};

struct V4l2TransportOptions {
  std::string device_path;  // /dev/video0
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double frame_rate_hz = 15.0;
  std::string pixel_format = "YUYV";
};

struct GpioTransportOptions {
  std::string chip = "gpiochip0";
  std::uint32_t line = 0;
  std::string edge = "rising";  // rising | falling | both

  // Whether an edge of this direction is one the source asks for.
  bool selects(GpioEdge::Direction direction) const {
    return direction == GpioEdge::Direction::kRising ? edge != "falling" : edge != "rising";
  }
};

enum class TransportKind { kUdp, kSerial, kCan, kV4l2, kGpio, kReplayOnly };

// The actuator's absolute angle encoder, read from a CAN frame of the index_source bus (angle_source:
// can_encoder): angle = raw / counts_per_turn · 2π (any 2π multiple; unwrapped by the angle model).
struct ActuatorEncoderOptions {
  drivers::CanSignalSpec signal;   // actuated_mount.encoder.{id, extended, offset_bytes, length_bytes, byte_order, signed}
  double counts_per_turn = 4096.0;
};

// Actuated tilted mount (Asterix/Telemax style): the lidar sits tilted on a continuously spinning axis.
struct ActuatedMountOptions {
  double tilt_deg = 45.0;                 // lidar axis tilt relative to the spin axis
  double nominal_rate_hz = 0.5;           // actuator turns per second
  std::string angle_source = "gpio_index_pulse";  // gpio_index_pulse | can_encoder | constant_speed
  std::string index_source;               // name of the source delivering the index pulse / encoder
  double sweep_turns = 0.5;               // a sweep is assembled per this many actuator turns (0.5 or 1)
  Rigid3d T_base_actuator;                // spin axis frame in the robot base frame
  std::optional<ActuatorEncoderOptions> encoder;  // required with angle_source: can_encoder
};

// Ouster lidar data sources: the sensor metadata JSON (beam angles, data format) the decoder needs.
struct OusterSourceOptions {
  std::filesystem::path metadata_path;  // ouster.metadata_path; a relative path is taken from the profile's folder
};

// Xsens MTi sources: optional start-up configuration of the output (live only, never on replay).
struct XsensSourceOptions {
  std::uint16_t imu_rate_hz = 0;   // xsens.imu_rate_hz: 0 = keep the device's stored configuration
  double ack_timeout_s = 0.5;      // xsens.ack_timeout_s: wait per command send
  int attempts = 3;                // xsens.attempts: sends per command before start-up fails
};

struct LidarOptions {
  double min_range_m = 0.3;
  double max_range_m = 100.0;
  std::string sweep_cut = "azimuth";  // azimuth | time
  double sweep_cut_azimuth_deg = 0.0;
  double sweep_window_s = 0.1;        // for sweep_cut: time
};

struct SourceOptions {
  std::string name;  // unique within the profile, [a-z0-9_]+
  DeviceKind device = DeviceKind::kVelodyneVlp16;
  TransportKind transport = TransportKind::kUdp;
  double expected_rate_hz = 0.0;  // packets (or frames) per second, for liveness; 0 = not monitored
  bool critical = true;           // a dead critical source stops the systemd watchdog pet
  QueueOptions queue;
  UdpTransportOptions udp;
  SerialTransportOptions serial;
  CanTransportOptions can;
  V4l2TransportOptions v4l2;
  GpioTransportOptions gpio;
  Rigid3d T_base_sensor;  // mount.translation_m / mount.rotation_rpy_deg
  std::optional<ActuatedMountOptions> actuated_mount;
  std::optional<LidarOptions> lidar;  // lidar devices only
  std::optional<OusterSourceOptions> ouster;  // ouster sources with a data stream
  XsensSourceOptions xsens;                   // xsens_mti sources
  // canopen_track_encoders sources: track_encoders.* (drivers/can/track_encoder_config.h); absent =
  // the CANopen TPDO preset with its defaults.
  std::optional<drivers::TrackEncoderConfig> track_encoders;
};

struct RecordingOptions {
  std::string compression = "zstd";  // zstd | lz4 | none
  std::uint32_t chunk_size_bytes = 4 * 1024 * 1024;
  double chunk_max_duration_s = 0.5;  // a chunk is closed and written at least this often (SIGKILL bound)
  std::uint32_t queue_depth = 8192;
};

struct HealthOptions {
  double period_s = 0.5;              // monitor tick, also the status/watchdog cadence
  double liveness_factor = 5.0;       // source dead when silent longer than factor / expected_rate_hz
  double min_silence_s = 0.5;         // but never declared dead sooner than this
  double stage_stall_s = 1.0;         // a stage is stalled when its heartbeat is older than this
};

struct RealtimeOptions {
  bool enabled = true;
  int source_priority = 50;  // SCHED_FIFO priority for device threads
  int stage_priority = 40;   // SCHED_FIFO priority for pipeline stages
};

struct MappingOptions {
  double voxel_size_m = 0.05;      // point cloud accumulator voxel filter
  std::uint32_t max_points = 20000000;
  // The 2D slice (rt/map, `cairn map --map-dir`): map-frame heights relative to the base at the start.
  double slice_resolution_m = 0.05;
  double slice_obstacle_min_height_m = 0.1;
  double slice_obstacle_max_height_m = 1.5;
};

// The odometry cairnd runs (sweep_odometry.h): wheel-inertial odometry on the first xsens_mti IMU and
// the first canopen_track_encoders source, lidar-inertial odometry on the first Velodyne or Ouster.
struct OdometryOptions {
  bool enabled = true;                      // runs only when the profile has all three sources
  bool continuous_time = true;              // false: one pose per sweep (discrete ablation)
  int control_points_per_sweep = 2;         // free control points per sweep; 1..16
  bool odometry_shaped_poses = true;        // poses between control points follow the WIO's motion
  double odometry_translation_weight = 20;  // 1/m, relative-pose term of eq. 5.12
  double odometry_rotation_weight = 50;     // 1/rad
  double gravity_weight = 0;                // 1/rad, tilt against the wheel-inertial odometry's gravity; 0 = off
  double submap_fine_max_range_m = 0.0;     // the submaps' finest level takes beams up to this long; 0 = all
  int submap_insertions = 40;               // sweeps inserted into a submap before it finishes; 2..100000
  // How much of each sweep the lidar odometry uses (LidarInertialOdometryOptions).
  double registration_voxel_m = 0.2;        // voxel filter of the registration points; 0..10
  int max_registration_points = 3000;       // then every k-th; 100..1000000
  double insertion_voxel_m = 0.05;          // voxel filter before insertion; 0 = every point; 0..10
  int max_iterations = 12;                  // Levenberg-Marquardt iterations per sweep; 1..1000
  // Ablations (issue 6 item 5), same data, configuration only:
  int tsdf_levels = 2;                      // submap TSDF resolutions (3x apart); 1 = single resolution; 1..4
  bool euclidean_update = false;            // tsdf_update: euclidean (along ring-scan normals) or projective
  bool probability_matching = false;        // matching: probability (occupancy grids, Cartographer's residual) or tsdf
  double path_period_s = 1.0;               // rt/path at most this often; 0: off
};

// Loop closure on the lidar-inertial odometry's submaps (mapping/slam3d/global_slam_3d.h): a 3D pose
// graph, branch-and-bound constraint search on worker threads, background optimisation.
struct LoopClosureOptions {
  bool enabled = false;                     // `cairn map --loop-closure` turns it on for one run
  int search_threads = 1;                   // constraint-search workers; 1..64
  int search_level = 1;                     // level of the odometry's multi-resolution submaps searched
                                            // and kept for loop closure (0 = finest); 0..7
  double max_constraint_distance_m = 15.0;  // candidate submaps: origin within this of the sweep
  double search_window_xy_m = 3.0;          // half-widths of the branch-and-bound window
  double search_window_z_m = 0.5;
  double search_window_yaw_deg = 20.0;
  double max_mean_abs_tsdf_m = 0.05;        // acceptance threshold (eq. 5.18, per point)
  double min_overlap_fraction = 0.3;        // acceptance: share of points on observed voxels
  double max_verified_rms_m = 0.0;          // verification at the refined pose (RMS interpolated TSDF); 0 = off
  double min_verified_fraction = 0.0;       // verification: share of points where the map is valid
  double huber_scale = 5.0;                 // pose graph: Huber scale on loop closures, in whitened units
  int optimize_every_n_sweeps = 20;         // background optimisation cadence; 1..100000
  // cairnd's live map (/map/points, /map) is rebuilt at the optimised poses at most this often; each
  // rebuild costs a worker thread seconds of CPU on a large map; 0 = after every optimisation; 0..3600
  double live_map_period_s = 15.0;
  // State (global_slam_3d.h: save/load); paths relative to the profile's folder. Need enabled: true.
  std::filesystem::path save_state;         // written atomically at shutdown, after the final optimisation; empty: none
  std::filesystem::path load_state;         // loaded at start-up: mapping continues in it, or localises (localize)
  bool localize = false;                    // localise in the frozen loaded map; needs load_state
  // Localisation seed: x_m, y_m, z_m, yaw_deg of the odometry frame in the map; absent: the start is
  // unknown and a global search over every loaded submap places it.
  std::optional<std::array<double, 4>> initial_pose;
  // Localisation: after this many windowed searches in a row found nothing (the robot is lost), search
  // the whole map again; 0 = never.
  std::int32_t global_search_after_rejections = 0;
};

// The DDS outlet (tools/daemon/dds_outlet.h): ROS 2-compatible topics on Cyclone DDS.
struct DdsOptions {
  bool enabled = false;              // off by default: DDS discovery goes out on every interface
  std::uint32_t domain_id = 0;       // ROS_DOMAIN_ID of the ground station; 0..232
  std::filesystem::path config_file; // Cyclone XML (relative: to the profile's folder); empty: Cyclone's
                                     // own (CYCLONEDDS_URI or built-in defaults)
  std::string enclave = "/";         // participant USER_DATA enclave=<enclave>;
  double points_max_rate_hz = 0.0;   // rt/points at most this often; 0: every sweep
  double map_points_period_s = 2.0;  // rt/map/points (accumulated cloud) at most this often; 0: off
  double status_period_s = 1.0;      // rt/cairn/status; 0: off
  bool tf_static = true;             // rt/tf_static with the sensor mounts
  bool commands = true;              // subscribe rt/cairn/command, answer on rt/cairn/command_ack
  bool velocity_commands = true;     // with a drive: subscribe rt/cmd_vel (geometry_msgs/Twist, teleop)
  bool cameras = true;               // rt/camera/<source>/compressed for every v4l2_camera source
  double camera_max_rate_hz = 5.0;   // each camera topic at most this often; 0: every frame
  bool occupancy_grid = true;        // rt/map (2D slice) with every rt/map/points
  // iceoryx shared memory for same-host subscribers (shared_memory_supervisor.h); UDP stays on for the rest.
  bool shared_memory = false;               // off by default: needs iox-roudi (Debian package iceoryx)
  std::string roudi_command = "iox-roudi";  // started when no RouDi runs: program (PATH) and arguments
  double roudi_start_timeout_s = 5.0;       // RouDi start + SHM probe; past it: UDP only; 0.1..120
  // The outlet thread polls for this long before and after each predicted /odom hand-over (the odometry
  // is periodic), so the hand-over costs no futex wake-up; 0: it only sleeps. 0..2000 us.
  double handover_spin_us = 0.0;
};

// cairnd's motor command path (drive.*, track_drive.h): body-twist setpoints from the operator
// (rt/cmd_vel) become left/right track speeds, limited and dead-man supervised, sent as CAN frames on
// the bus of a canopen_track_encoders source. Absent: cairnd never sends a motor command.
struct DriveOptions {
  bool enabled = false;
  std::string source;                     // drive.source: the canopen_track_encoders source
  drivers::TrackCommandEncoding command;  // drive.command (track_command_encoder.h); default: RPDO1 0x60FF
                                          // of the encoder nodes, in the encoders' velocity units
  drivers::MotorCommandOptions limits;    // track_width_m, slip_factor, max_track_speed_m_s,
                                          // max_track_acceleration_m_s2, deadman_timeout_s
  double period_s = 0.02;                 // drive.period_s: control cycle (a command frame pair each)
};

struct RobotProfile {
  std::filesystem::path source_file;
  std::string name;         // profile name (the file stem)
  std::string description;
  std::string base_frame = "base_link";
  std::vector<SourceOptions> sources;
  RecordingOptions recording;
  HealthOptions health;
  RealtimeOptions realtime;
  MappingOptions mapping;
  OdometryOptions odometry;
  LoopClosureOptions loop_closure;
  DdsOptions dds;
  DriveOptions drive;

  const SourceOptions* find_source(const std::string& source_name) const;
};

// The sources the odometry runs on; nullopt when odometry.enabled is false or one of them is missing.
struct OdometrySources {
  const SourceOptions* lidar = nullptr;   // Velodyne, or Ouster with metadata
  const SourceOptions* imu = nullptr;     // xsens_mti
  const SourceOptions* tracks = nullptr;  // canopen_track_encoders
};
std::optional<OdometrySources> odometry_sources(const RobotProfile& profile);

// Throws cairn::ConfigError on any problem, with file:line:column.
RobotProfile load_robot_profile(const std::filesystem::path& path);

// The track encoder layout a canopen_track_encoders source uses: track_encoders.*, or the CANopen TPDO
// preset with its defaults.
drivers::TrackEncoderConfig track_encoder_config_of(const SourceOptions& source);

const char* to_string(DeviceKind kind);
// VLP-16, VLP-32C or HDL-32E: the devices the Velodyne decoder handles.
bool is_velodyne(DeviceKind device);
const char* to_string(TransportKind kind);
const char* to_string(OverflowPolicy policy);

}  // namespace cairn::daemon
