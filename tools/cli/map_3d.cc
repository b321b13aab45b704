#include "map_3d.h"

#include <cstdio>
#include <exception>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/daemon/loop_closure_summary.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"

namespace cairn::cli {

void add_map_3d_options(CLI::App& command, Map3dArguments& arguments) {
  command.add_flag("--discrete", arguments.discrete,
                   "3D (MCAP input): one pose per sweep instead of the continuous-time trajectory (ablation)");
  command.add_option("--duration-s", arguments.duration_s, "3D (MCAP input): map only the first seconds")
      ->check(CLI::PositiveNumber);
  command.add_flag("--sweep-poses", arguments.sweep_poses_only,
                   "3D (MCAP input): trajectory with one pose per sweep end (default: at IMU rate)");
  command.add_flag("--loop-closure", arguments.loop_closure,
                   "3D (MCAP input): loop closure and pose-graph optimisation (the profile's loop_closure "
                   "section; on even if it says enabled: false)");
}

int run_map_3d(const Map3dArguments& a) {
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
  if (a.map_dir) options.map_dir = *a.map_dir;
  if (a.loop_closure && !options.loop_closure) options.loop_closure = daemon::global_slam_3d_options(profile.loop_closure);
  const Result<daemon::RecordingMapper3dResult> r = daemon::map_recording_3d(a.recording, profile, options);
  if (!r) {
    fmt::print(stderr, "cairn map: {}\n", r.error().message);
    return 1;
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
    }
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
  return 0;
}

}  // namespace cairn::cli
