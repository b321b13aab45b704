#include "map_3d.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/daemon/loop_closure_summary.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"

namespace cairn::cli {

void add_map_3d_options(CLI::App& command, Map3dArguments& arguments) {
  command.add_flag("--discrete", arguments.discrete,
                   "3D (MCAP input): one pose per sweep instead of the continuous-time trajectory (ablation)");
  command.add_option("--duration-s", arguments.duration_s, "3D (MCAP input): map only the first seconds")
      ->check(CLI::PositiveNumber);
  command.add_flag("--sweep-poses", arguments.sweep_poses_only,
                   "3D (MCAP input): trajectory with one pose per sweep end (default: at IMU rate)");
  command.add_option("--wheel-inertial-trajectory", arguments.wheel_inertial_trajectory,
                     "3D (MCAP input): also write the wheel-inertial odometry alone (TUM, odom frame, IMU rate): "
                     "the baseline the lidar odometry corrects");
  command.add_flag("--loop-closure", arguments.loop_closure,
                   "3D (MCAP input): loop closure and pose-graph optimisation (the profile's loop_closure "
                   "section; on even if it says enabled: false)");
}

namespace {

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct StateFigures {
  double save_s = 0.0;
  double load_s = 0.0;
  std::uintmax_t file_bytes = 0;
};

}  // namespace

int run_map_3d(const Map3dArguments& a) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!a.initial_pose.empty() && a.initial_pose.size() != 3 && a.initial_pose.size() != 4) {
    fmt::print(stderr, "cairn map: --initial-pose takes X_M Y_M YAW_DEG or X_M Y_M Z_M YAW_DEG\n");
    return 2;
  }
  daemon::RobotProfile profile;
  try {
    profile = daemon::load_robot_profile(a.profile);
  } catch (const std::exception& e) {
    fmt::print(stderr, "cairn map: {}\n", e.what());
    return 2;
  }
  daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
  options.discrete = options.discrete || a.discrete;  // --discrete, or the profile's continuous_time: false
  options.duration_limit_s = a.duration_s;
  options.poses_at_imu_rate = !a.sweep_poses_only;
  options.wheel_inertial_poses = a.wheel_inertial_trajectory.has_value();
  if (a.map_dir) options.map_dir = *a.map_dir;
  const bool wants_global_slam = a.loop_closure || a.save_state || a.load_state;
  if (wants_global_slam && !options.loop_closure) options.loop_closure = daemon::global_slam_3d_options(profile.loop_closure);
  if (options.loop_closure && options.loop_closure->matcher.map_level >= profile.odometry.tsdf_levels) {
    fmt::print(stderr, "cairn map: {}: loop_closure.search_level {} is not a level of the odometry's {}-level submaps "
                       "(odometry.tsdf_levels)\n",
               a.profile.string(), options.loop_closure->matcher.map_level, profile.odometry.tsdf_levels);
    return 2;
  }
  // The back-end is made here (new, or loaded to continue or localise), so that its state can be saved
  // after the run; lockstep: the same recording always gives the same map.
  StateFigures state;
  std::unique_ptr<mapping::GlobalSlam3d> back_end;
  if (options.loop_closure) {
    mapping::GlobalSlam3dOptions slam = *options.loop_closure;
    slam.lockstep = true;
    if (a.localize) slam.mode = mapping::GlobalSlam3dMode::kLocalization;
    const std::vector<double>& p = a.initial_pose;
    // No guess of where the recording starts: the global search over every loaded submap places it.
    if (a.localize && p.empty()) daemon::search_globally_for_the_start(slam);
    if (!p.empty()) {
      const double z_m = p.size() == 4 ? p[2] : 0.0;
      slam.initial_T_world_local =
          Rigid3d::from_translation_rpy({p[0], p[1], z_m}, 0.0, 0.0, p.back() * std::numbers::pi / 180.0);
    }
    if (a.load_state) {
      const auto load_start = std::chrono::steady_clock::now();
      Result<std::unique_ptr<mapping::GlobalSlam3d>> loaded = mapping::GlobalSlam3d::load(*a.load_state, slam);
      if (!loaded) {
        fmt::print(stderr, "cairn map: {}\n", loaded.error().message);
        return 1;
      }
      state.load_s = seconds_since(load_start);
      back_end = std::move(*loaded);
      if (!a.quiet) {
        const mapping::GlobalSlam3dStatistics s = back_end->statistics();
        fmt::print(stderr, "cairn map: loaded {} ({} sweeps, {} submaps) in {:.3f} s; {}\n", a.load_state->string(),
                   s.loaded_sweeps, s.submaps, state.load_s,
                   a.localize ? "localising" : "continuing after its last sweep");
      }
    } else {
      try {
        back_end = std::make_unique<mapping::GlobalSlam3d>(slam);
      } catch (const std::invalid_argument& e) {
        fmt::print(stderr, "cairn map: {}: loop_closure: {}\n", a.profile.string(), e.what());
        return 2;
      }
    }
    options.back_end = back_end.get();
  }
  const Result<daemon::RecordingMapper3dResult> r = daemon::map_recording_3d(a.recording, profile, options);
  if (!r) {
    fmt::print(stderr, "cairn map: {}\n", r.error().message);
    return 1;
  }
  if (a.save_state) {
    const auto save_start = std::chrono::steady_clock::now();
    if (Result<void> saved = back_end->save(*a.save_state); !saved) {
      fmt::print(stderr, "cairn map: {}\n", saved.error().message);
      return 1;
    }
    state.save_s = seconds_since(save_start);
    std::error_code ec;
    state.file_bytes = std::filesystem::file_size(*a.save_state, ec);
  }
  if (r->unplaced_imu_rate_poses > 0) {
    fmt::print(stderr, "cairn map: {} IMU-rate poses left out: their sweeps are before the loaded state's last one but "
                       "not in it (another recording?)\n", r->unplaced_imu_rate_poses);
  }
  if (a.wheel_inertial_trajectory) {
    if (Result<void> w = mapping::write_tum_trajectory_file(a.wheel_inertial_trajectory->string(), r->wheel_inertial_poses);
        !w) {
      fmt::print(stderr, "cairn map: {}\n", w.error().message);
      return 1;
    }
  }
  const mapping::Trajectory3d& poses = a.sweep_poses_only ? r->sweep_poses : r->imu_rate_poses;
  if (Result<void> w = mapping::write_tum_trajectory_file(a.trajectory.string(), poses); !w) {
    fmt::print(stderr, "cairn map: {}\n", w.error().message);
    return 1;
  }
  const double rtf = r->wall_time_s > 0.0 ? r->recording_duration_s / r->wall_time_s : 0.0;
  if (a.map_dir) {
    nlohmann::json j{{"recording", a.recording.string()},
                     {"profile", a.profile.string()},
                     {"discrete", a.discrete},
                     {"sweeps", r->sweeps},
                     {"registered_sweeps", r->registered_sweeps},
                     {"lidar_packets", r->lidar_packets},
                     {"imu_samples", r->imu_samples},
                     {"track_samples", r->track_samples},
                     {"decode_errors", r->decode_errors},
                     {"map_points", r->map_points},
                     {"slice", r->slice_cells[0] > 0 ? "occupancy.png" : ""},
                     {"recording_duration_s", r->recording_duration_s},
                     {"wall_time_s", r->wall_time_s},
                     {"lio_solve_time_s", r->solve_time_s},
                     {"real_time_factor", rtf}};
    if (r->loop_closure) {
      j["loop_closure"] = daemon::loop_closure_summary_json(*r->loop_closure);
      const mapping::GlobalSlam3dStatistics& s = *r->loop_closure;
      if (a.localize) {
        j["localization"] = {{"map_state", a.load_state->string()},
                             {"loaded_sweeps", s.loaded_sweeps},
                             {"sweeps", s.localization_sweeps},
                             {"searched_sweeps", s.localization_searched_sweeps},
                             {"matched_sweeps", s.localization_matched_sweeps},
                             {"relocalizations", s.relocalizations},
                             {"initial_pose", a.initial_pose.empty() ? "global search" : "given"},
                             {"global_searches", s.global_searches},
                             {"global_fixes", s.global_fixes},
                             {"global_ambiguous", s.global_ambiguous},
                             {"global_search_cpu_s", s.global_search_cpu_s},
                             {"last_global_search_wall_s", s.last_global_search_wall_s},
                             {"state_load_s", state.load_s}};
      } else if (a.load_state) {
        j["continued"] = {{"map_state", a.load_state->string()},
                          {"loaded_sweeps", s.loaded_sweeps},
                          {"skipped_sweeps", r->skipped_sweeps},
                          {"unplaced_imu_rate_poses", r->unplaced_imu_rate_poses},
                          {"state_load_s", state.load_s}};
      }
    }
    if (a.save_state) {
      j["saved_state"] = {{"file", a.save_state->string()}, {"bytes", state.file_bytes}, {"save_s", state.save_s}};
    }
    j["cpu_time_s"] = process_cpu_seconds();
    std::ofstream(*a.map_dir / "summary.json") << j.dump(2) << "\n";
  }
  if (!a.quiet && a.map_dir && r->slice_cells[0] > 0) {
    fmt::print("2D slice: {}x{} cells -> {}\n", r->slice_cells[0], r->slice_cells[1],
               (*a.map_dir / "occupancy.png").string());
  }
  if (!a.quiet) {
    fmt::print("mapped {:.1f} s: {} sweeps ({} registered), {} IMU / {} track samples, {} decode errors, "
               "{} poses, {} map points; wall {:.2f} s (LIO solve {:.2f} s), real-time factor {:.2f}\n",
               r->recording_duration_s, r->sweeps, r->registered_sweeps, r->imu_samples, r->track_samples,
               r->decode_errors, poses.size(), r->map_points, r->wall_time_s, r->solve_time_s, rtf);
    if (r->loop_closure) {
      const mapping::GlobalSlam3dStatistics& s = *r->loop_closure;
      fmt::print("loop closure: {} submaps, {} searches, {} accepted, {} dropped, {} optimisations; search CPU "
                 "{:.2f} s, optimisation {:.2f} s\n",
                 s.submaps, s.searches, s.accepted, s.dropped_searches, s.optimizations, s.search_cpu_s,
                 s.optimization_s);
    }
  }
  if (a.save_state && !a.quiet) {
    fmt::print("saved state {}: {:.2f} MB in {:.3f} s\n", a.save_state->string(), static_cast<double>(state.file_bytes) / 1e6,
               state.save_s);
  }
  if (a.localize && r->loop_closure) {
    const mapping::GlobalSlam3dStatistics& s = *r->loop_closure;
    fmt::print("localised {} of {} searched sweeps ({} sweeps) against {} loaded submaps ({} relocalisations); wall "
               "{:.2f} s, CPU {:.2f} s\n",
               s.localization_matched_sweeps, s.localization_searched_sweeps, s.localization_sweeps, s.submaps,
               s.relocalizations, seconds_since(wall_start), process_cpu_seconds());
    if (s.global_searches > 0 || a.initial_pose.empty()) {
      fmt::print("global search: {} searches, {} fixes, {} ambiguous; CPU {:.2f} s, last one {:.2f} s wall\n",
                 s.global_searches, s.global_fixes, s.global_ambiguous, s.global_search_cpu_s,
                 s.last_global_search_wall_s);
    }
  }
  return 0;
}

}  // namespace cairn::cli
