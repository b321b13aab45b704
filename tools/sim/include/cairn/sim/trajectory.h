#pragma once
// The robot's simulated motion: a tracked vehicle driving a scripted path over the world's terrain,
// precomputed at 1 kHz. Each step casts rays down at sample points along both tracks; every track
// rests on the upper convex hull of its contact heights around its centre (so it tips abruptly over a
// ramp edge once the centre passes it), roll comes from the two track heights, then z/roll/pitch are
// low-pass filtered with `smoothing_s`. Slip regions scale the actual motion against the commanded
// track speeds (what the encoders report). Deterministic for a given seed.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "cairn/core/transform.h"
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

class Trajectory {
 public:
  static constexpr double kStepS = 0.001;

  // Simulates [0, duration_s] (plus a small margin for finite differences).
  Trajectory(const World& world, const RobotOptions& robot, double duration_s, std::uint64_t seed);

  // Interpolated state at t_s (clamped to the simulated span): position linear, rotation slerp.
  RobotState at(double t_s) const;
  Rigid3d pose(double t_s) const { return at(t_s).T_world_base; }
  double duration_s() const { return duration_s_; }
  // Length of the horizontal path actually driven.
  double distance_m() const { return distance_m_; }

  // TUM lines "t x y z qx qy qz qw" at `rate_hz` over [0, duration], t = start_time_s + sim time.
  void write_tum(const std::filesystem::path& file, double rate_hz, double start_time_s) const;

 private:
  std::vector<RobotState> states_;
  double duration_s_ = 0.0;
  double distance_m_ = 0.0;
};

}  // namespace cairn::sim
