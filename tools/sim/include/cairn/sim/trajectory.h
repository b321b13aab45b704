#pragma once
// The robot's simulated motion: a tracked vehicle over the world's terrain, stepped at 1 kHz. Each step
// casts rays down at sample points along both tracks; every track rests on the upper convex hull of its
// contact heights around its centre (so it tips abruptly over a ramp edge once the centre passes it),
// roll comes from the two track heights, then z/roll/pitch are low-pass filtered with `smoothing_s`.
// Slip regions scale the actual motion against the track speeds (what the encoders report).
// Two drives (RobotOptions::drive):
//  * scripted: a path controller drives `path`; the whole run is computed at construction.
//  * commanded: the track drives follow target speeds given with push_command() (cairnd's CANopen
//    RPDOs in cairn-sim --live), slewed at max_track_acceleration_m_s2 and clamped to
//    max_track_speed_m_s; when no command came for command_timeout_s the drives stop (their watchdog).
//    The motion is computed on demand: extend_to(t) steps up to t with the commands pushed so far, so
//    a command applies from the first step not yet computed (the caller keeps that horizon short).
// Deterministic for a given seed and command sequence.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "cairn/core/transform.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/world.h"

namespace cairn::sim {

struct RobotState {
  Rigid3d T_world_base;
  double left_track_m_s = 0.0;   // commanded track speeds (what the encoders measure)
  double right_track_m_s = 0.0;
  double left_track_m = 0.0;     // integrated commanded track travel
  double right_track_m = 0.0;
};

// A target speed for one track drive from sim time t_s on (commanded drive).
struct TrackDriveCommand {
  double t_s = 0.0;
  bool left = true;  // which drive
  double speed_m_s = 0.0;
};

class Trajectory {
 public:
  static constexpr double kStepS = 0.001;

  // Covers [0, duration_s] plus a small margin for finite differences. Scripted: computed here.
  // The world must outlive the trajectory.
  Trajectory(const World& world, const RobotOptions& robot, double duration_s, std::uint64_t seed);

  // Commanded drive: steps up to t_s (no further than the end of the run). A no-op when scripted.
  void extend_to(double t_s);
  // Commanded drive: a target for one drive; applies from the first step at or after max(t_s, computed).
  void push_command(const TrackDriveCommand& command);
  // The last computed step's time.
  double computed_s() const { return static_cast<double>(states_.size() - 1) * kStepS; }
  std::uint64_t commands_received() const { return commands_received_; }

  // Interpolated state at t_s: position linear, rotation slerp. Clamped to [0, end of the run]; a time
  // beyond computed_s() before the run is complete is a caller bug (std::logic_error).
  RobotState at(double t_s) const;
  Rigid3d pose(double t_s) const { return at(t_s).T_world_base; }
  double duration_s() const { return duration_s_; }
  // Length of the horizontal path actually driven.
  double distance_m() const { return distance_m_; }

  // TUM lines "t x y z qx qy qz qw" at `rate_hz` over [0, min(duration, computed)], t = start_time_s
  // + sim time.
  void write_tum(const std::filesystem::path& file, double rate_hz, double start_time_s) const;

  struct TrackLine {
    double z0 = 0.0;     // height under the track centre
    double slope = 0.0;  // dz/ds along the heading
    double at(double s) const { return z0 + slope * s; }
  };

 private:
  void step();
  // Scripted: commanded forward speed and yaw rate from the path controller.
  void path_controller(double& v, double& w);
  // Commanded: the drives' speeds after this step's commands, watchdog and slew.
  void drive_controller(double& v, double& w);

  const World& world_;
  RobotOptions robot_;
  Random random_;
  std::vector<RobotState> states_;
  std::size_t total_steps_ = 0;
  double duration_s_ = 0.0;
  double distance_m_ = 0.0;
  // Step state.
  double x_ = 0.0;
  double y_ = 0.0;
  double yaw_ = 0.0;
  TrackLine left_line_;
  TrackLine right_line_;
  double z_f_ = 0.0;
  double roll_f_ = 0.0;
  double pitch_f_ = 0.0;
  double slip_noise_ = 0.0;
  std::size_t path_index_ = 0;
  double waited_ = 0.0;
  double left_travel_ = 0.0;
  double right_travel_ = 0.0;
  // Commanded drive.
  std::vector<TrackDriveCommand> pending_;  // in arrival order
  double left_target_m_s_ = 0.0;
  double right_target_m_s_ = 0.0;
  double left_speed_m_s_ = 0.0;
  double right_speed_m_s_ = 0.0;
  double last_command_s_ = -1e9;
  std::uint64_t commands_received_ = 0;
};

}  // namespace cairn::sim
