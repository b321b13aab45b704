#pragma once
// A simulator scenario (tools/sim/scenarios/NAME.yaml): the world, the robot and its scripted path, and
// the simulated sensors, read with the strict ConfigMap reader (unknown keys, wrong types and values out
// of range throw cairn::ConfigError naming file:line:column). Paths inside the file (profile, meshes)
// are relative to the scenario file. Format: tools/sim/README.md.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/sim/world.h"

namespace cairn::sim {

struct PathStep {
  std::optional<Eigen::Vector2d> to_m;  // drive to this point ...
  double speed_m_s = 0.3;               // ... at this track speed
  double wait_s = 0.0;                  // or stand still this long
};

struct SlipRegion {
  Eigen::Vector2d min_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_m = Eigen::Vector2d::Zero();
  double slip = 0.0;    // fraction of the track motion lost, 0..0.95
  double jitter = 0.0;  // standard deviation of a slowly varying extra slip
};

enum class DriveMode : std::uint8_t {
  kScripted,   // the path controller drives `path`
  kCommanded,  // the track drives follow CANopen RPDO target velocities (cairn-sim --live)
};

struct RobotOptions {
  DriveMode drive = DriveMode::kScripted;
  // Commanded drive: the drives stop when no command came for this long (their watchdog), slew at
  // this acceleration and never exceed this speed.
  double command_timeout_s = 0.5;
  double max_track_acceleration_m_s2 = 2.0;
  double max_track_speed_m_s = 1.5;
  double track_width_m = 0.5;     // distance between the track centre lines
  double track_length_m = 0.8;    // ground contact length of a track
  double base_height_m = 0.1;     // base_link above the track contact line
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();
  double start_yaw_deg = 0.0;
  double start_z_m = 0.0;          // height of the ground at the start (where the down rays begin)
  double max_step_m = 0.35;        // ground found at most this far above the current track line
  double turn_rate_deg_s = 40.0;   // turning on the spot
  double smoothing_s = 0.04;       // low-pass time constant of z/roll/pitch (0: rigid, abrupt)
  bool loop_path = false;          // repeat the path until the end of the run
  std::vector<PathStep> path;
  std::vector<SlipRegion> slip_regions;
};

struct Vlp16Options {
  bool enabled = false;
  std::string source = "vlp16";   // profile source name
  double rpm = 600.0;
  double range_noise_m = 0.01;    // 1 sigma
  double start_azimuth_deg = 0.0;
  double max_range_m = 100.0;
  double fog_backscatter = 0.6;   // probability that an extinguished beam returns from the fog (short)
  double actuator_phase_deg = 0.0;
  // Relative ±amplitude and period of a sinusoidal actuator speed variation (mount_model.h); 0: constant.
  double actuator_speed_variation = 0.0;
  double actuator_speed_variation_period_s = 4.0;
  // With a gpio_index_pulse angle source: 1 σ of the index pulse's edge time stamp (clamped to ±4 σ).
  double index_pulse_jitter_s = 20e-6;
};

// `sensors.lidar: {type: ouster_os0_128, mode: 1024x10, ...}`: the Ouster OS0-128 simulator.
struct OusterOptions {
  bool enabled = false;
  std::string source = "os0";     // profile source name (an ouster source with ouster.metadata_path)
  std::string mode = "1024x10";   // 1024x10 or 2048x10; must match the metadata file
  double range_noise_m = 0.01;    // 1 sigma
  double max_range_m = 50.0;
  double fog_backscatter = 0.6;
  std::string imu_source;         // when set: LEGACY IMU packets on this ouster source's `imu` stream
};

struct ImuOptions {
  bool enabled = false;
  std::string source = "imu";
  double rate_hz = 100.0;                      // 100..400
  double gyro_noise_deg_s_sqrt_hz = 0.01;      // MTi-100 datasheet
  double accel_noise_ug_sqrt_hz = 60.0;
  double gyro_bias_stability_deg_h = 10.0;     // initial bias sigma and random-walk scale
  double accel_bias_stability_mg = 0.04;
};

struct TracksOptions {
  bool enabled = false;
  std::string source = "tracks";
  double sync_period_s = 0.01;        // SYNC, then one TPDO per node
  double heartbeat_period_s = 0.1;
  double counts_per_motor_rev = 4096.0;
  double gear_ratio = 1.0;
  double sprocket_radius_m = 0.1;
  double speed_noise_m_s = 0.002;
};

struct RadarOptions {
  bool enabled = false;
  std::string source = "radar";
  double rate_hz = 10.0;
  double fov_azimuth_deg = 120.0;
  double fov_elevation_deg = 30.0;
  int azimuth_rays = 48;
  int elevation_rays = 8;
  double max_range_m = 20.0;
  double position_noise_m = 0.03;
  double detection_probability = 0.7;
  std::uint32_t max_detections = 100;
};

// A point gamma source: dose rate at 1 m in air (µSv/h), falling off with the inverse square.
struct RadiationSource {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double dose_rate_usv_h_at_1m = 0.0;
};

// A Safecast bGeigie Nano on the robot: every 5 s one log line (drivers' append_bgeigie_line) on its
// serial port. Counts are Poisson at (background + the sources' dose rates, each attenuated by
// exp(-attenuation_per_m x the path through solids)) x cpm_per_usv_h; CPM is the sum of the last 12
// five-second counts, valid once 12 are in (as the device reports it). GPS invalid (indoors).
struct DosimeterOptions {
  bool enabled = false;
  std::string source = "dosimeter";
  std::vector<RadiationSource> sources;
  double background_usv_h = 0.1;
  double attenuation_per_m = 15.0;    // ~ concrete at 662 keV (Cs-137); one value for every solid
  double cpm_per_usv_h = 334.0;       // LND 7317 (Safecast)
  std::uint32_t device_id = 3001;
};

struct Scenario {
  std::filesystem::path file;
  std::string name;  // file stem
  std::string description;
  std::filesystem::path profile;  // resolved
  double duration_s = 30.0;
  double start_time_s = 1000.0;   // receive time of t = 0 (monotonic-like clock)
  std::shared_ptr<World> world;   // committed
  RobotOptions robot;
  Vlp16Options vlp16;
  OusterOptions ouster;
  ImuOptions imu;
  TracksOptions tracks;
  RadarOptions radar;
  DosimeterOptions dosimeter;
};

// Throws cairn::ConfigError (syntax, schema) or std::runtime_error (a mesh that cannot be read).
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace cairn::sim
