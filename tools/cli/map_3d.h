#pragma once
// `cairn map` on an MCAP raw recording: 3D lidar-inertial odometry of the recording
// (cairn/daemon/recording_mapper_3d.h), the trajectory as TUM and optionally the merged map (PLY).
// The `map` subcommand dispatches MCAP inputs here; add_map_3d_options() registers the flags this mode
// reads on a CLI11 (sub)command.

#include <filesystem>
#include <optional>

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
  bool loop_closure = false;             // loop closure and pose graph even if the profile has it off
  bool quiet = false;
};

// Registers --discrete, --duration-s, --sweep-poses, --loop-closure (the positional/required options stay with the caller).
void add_map_3d_options(CLI::App& command, Map3dArguments& arguments);

// Exit code: 0 success, 1 mapping or output failure, 2 bad profile / unsupported input.
int run_map_3d(const Map3dArguments& a);

}  // namespace cairn::cli
