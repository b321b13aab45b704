#pragma once
// `cairn map` on an MCAP raw recording: 3D lidar-inertial odometry of the recording
// (cairn/daemon/recording_mapper_3d.h), the trajectory as TUM and optionally the merged map (PLY).
// The `map` subcommand dispatches MCAP inputs here; add_map_3d_options() registers the flags this mode
// reads on a CLI11 (sub)command.
// State (global_slam_3d_state_file.h): the GlobalSlam3d back-end is made here (GlobalSlam3d::load with
// load_state) and handed to the recording mapper; save_state writes its state after the run
// (GlobalSlam3d::save; loop closure on). load_state alone continues the map: the recording's sweeps
// stamped at or before the state's last one are not given to the back-end again (the odometry still
// runs over them), and the trajectory is the loaded sweeps' optimised poses followed by the new ones.
// load_state + localize localises the recording in a saved map (the trajectory is then this
// recording's poses in the map's frame, initial_pose placing its start; without initial_pose the
// back-end's global search over every loaded submap places it (GlobalSlam3dOptions::unknown_initial_pose;
// the fix re-seeds the sweeps before it, so the final trajectory holds them placed too).

#include <filesystem>
#include <optional>
#include <vector>

#include <CLI/CLI.hpp>

namespace cairn::cli {

struct Map3dArguments {
  std::filesystem::path recording;       // MCAP raw recording (cairnd, cairn import, cairn-sim)
  std::filesystem::path profile;         // robot profile it was recorded with
  std::filesystem::path trajectory;      // TUM output: T_local_base
  std::optional<std::filesystem::path> map_dir;  // map.ply (+ summary.json) here
  bool discrete = false;                 // one pose per sweep instead of the continuous-time trajectory
  std::optional<double> duration_s;      // map only the first seconds of the recording
  bool sweep_poses_only = false;         // trajectory: one pose per sweep end (default: IMU rate)
  std::optional<std::filesystem::path> wheel_inertial_trajectory;  // TUM output: the wheel-inertial odometry alone
  bool loop_closure = false;             // loop closure and pose graph even if the profile has it off
  bool quiet = false;
  std::optional<std::filesystem::path> save_state;  // GlobalSlam3d state after the run
  std::optional<std::filesystem::path> load_state;  // start from this saved state
  bool localize = false;                 // with load_state: localise in the loaded map
  std::vector<double> initial_pose;      // localisation: x_m y_m yaw_deg or x_m y_m z_m yaw_deg of the start in the map;
                                         // empty: placed by the global search
};

// Registers --discrete, --duration-s, --sweep-poses, --loop-closure (the positional/required options stay with the caller).
void add_map_3d_options(CLI::App& command, Map3dArguments& arguments);

// Exit code: 0 success, 1 mapping, state or output failure, 2 bad profile / unsupported input or flags.
int run_map_3d(const Map3dArguments& a);

}  // namespace cairn::cli
