// cairn map: offline 2D SLAM of a CARMEN log (FLASER/ROBOTLASER1 + ODOM), writes the trajectory as TUM
// (one line per input scan, input order) and optionally the map image and a run summary. MCAP raw
// recordings go to the 3D mode (map_3d.h). --save-state writes the whole SLAM state after the run
// (slam_2d_state_file.h); --load-state continues mapping from a saved state with the log's scans
// stamped after the last loaded one (the trajectory then holds the loaded scans first), or with --localize tracks the log in the loaded map without
// changing it (the trajectory holds the localised poses of this log's scans only). For MCAP input the same
// flags save the 3D back-end's state, continue a saved 3D map with a recording's later sweeps and
// localise a recording in a saved 3D map (map_3d.h).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/core/config_error.h"
#include "cairn/daemon/profile.h"
#include "cairn/drivers/carmen/carmen_log_reader.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam2d/map_image_2d.h"
#include "cairn/mapping/slam2d/slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"
#include "commands.h"
#include "map_3d.h"

namespace cairn::cli {
namespace {

struct MapArguments {
  std::filesystem::path log;
  std::filesystem::path profile;
  std::filesystem::path slam_config;  // empty: <profile dir>/../slam2d/<profile stem>.yaml
  std::filesystem::path trajectory;
  std::filesystem::path map_dir;
  std::optional<bool> lockstep;       // overrides loop_closure.deterministic
  std::optional<unsigned> threads;    // overrides loop_closure.threads
  bool no_loop_closure = false;
  bool quiet = false;
  std::filesystem::path save_state;   // write the SLAM state here after the run
  std::filesystem::path load_state;   // start from this saved state
  bool localize = false;              // with load_state: localisation against the frozen map
  std::vector<double> initial_pose;   // localisation: x_m y_m theta_deg of the first scan in the map (3D: also x y z yaw)
  std::optional<std::size_t> max_scans;  // only the first N scans of the log
  Map3dArguments three_d;             // flags of the MCAP (3D) mode
};

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

bool starts_with_mcap_magic(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[5] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == 5 && static_cast<unsigned char>(magic[0]) == 0x89 && std::string(magic + 1, 4) == "MCAP";
}

std::filesystem::path default_slam_config(const std::filesystem::path& profile) {
  return profile.parent_path().parent_path() / "slam2d" / (profile.stem().string() + ".yaml");
}

int run_map(const MapArguments& a) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (starts_with_mcap_magic(a.log)) {
    // A raw recording (cairnd, cairn import, cairn-sim): 3D lidar-inertial odometry.
    Map3dArguments three_d = a.three_d;
    three_d.recording = a.log;
    three_d.profile = a.profile;
    three_d.trajectory = a.trajectory;
    if (!a.map_dir.empty()) three_d.map_dir = a.map_dir;
    three_d.quiet = a.quiet;
    if (!a.save_state.empty()) three_d.save_state = a.save_state;
    if (!a.load_state.empty()) three_d.load_state = a.load_state;
    three_d.localize = a.localize;
    three_d.initial_pose = a.initial_pose;
    return run_map_3d(three_d);
  }
  if (!a.initial_pose.empty() && a.initial_pose.size() != 3) {
    fmt::print(stderr, "cairn map: --initial-pose of a 2D log takes X_M Y_M THETA_DEG\n");
    return 2;
  }
  const daemon::RobotProfile profile = daemon::load_robot_profile(a.profile);
  const daemon::SourceOptions* laser = nullptr;
  for (const daemon::SourceOptions& s : profile.sources) {
    if (s.device == daemon::DeviceKind::kCarmenLaserLog) laser = &s;
  }
  if (laser == nullptr) {
    fmt::print(stderr, "cairn map: profile {} has no carmen_laser_log source (3D mapping reads MCAP raw recordings)\n",
               a.profile.string());
    return 2;
  }
  const std::filesystem::path slam_path = a.slam_config.empty() ? default_slam_config(a.profile) : a.slam_config;
  if (!std::filesystem::exists(slam_path)) {
    fmt::print(stderr, "cairn map: SLAM parameter file {} not found (give --slam-config)\n", slam_path.string());
    return 2;
  }
  mapping::Slam2dOptions options = mapping::load_slam2d_options(slam_path);
  if (a.lockstep) options.loop_closure.deterministic = *a.lockstep;
  if (a.threads) options.loop_closure.threads = *a.threads;
  if (a.no_loop_closure) options.loop_closure.enabled = false;
  if (a.localize) options.mode = mapping::Slam2dMode::kLocalization;

  drivers::CarmenLogReaderOptions reader;
  if (laser->lidar) {
    reader.parse.range_min_m = static_cast<float>(laser->lidar->min_range_m);
    reader.parse.flaser_range_max_m = static_cast<float>(laser->lidar->max_range_m);
    options.local.min_range_m = std::max(options.local.min_range_m, reader.parse.range_min_m);
  }
  Result<drivers::CarmenLog> log = drivers::read_carmen_log(a.log.string(), reader);
  if (!log) {
    fmt::print(stderr, "cairn map: {}\n", log.error().message);
    return 1;
  }
  if (log->scans.empty()) {
    fmt::print(stderr, "cairn map: {} holds no laser scans (FLASER / ROBOTLASER1)\n", a.log.string());
    return 1;
  }
  if (!a.quiet) {
    fmt::print(stderr, "cairn map: {}: {} scans, {} odometry messages; parameters {}\n", a.log.string(),
               log->scans.size(), log->odometry.size(), slam_path.string());
  }

  std::unique_ptr<mapping::Slam2d> loaded;
  if (!a.load_state.empty()) {
    Result<std::unique_ptr<mapping::Slam2d>> state = mapping::Slam2d::load(a.load_state, options);
    if (!state) {
      fmt::print(stderr, "cairn map: {}\n", state.error().message);
      return 1;
    }
    loaded = std::move(*state);
    if (!a.quiet) {
      const mapping::Slam2dStatistics s = loaded->statistics();
      fmt::print(stderr, "cairn map: loaded {} ({} submaps, {} scan nodes, {} loop closures){}\n", a.load_state.string(),
                 s.submaps, s.scan_nodes, s.loop_closures, a.localize ? "; localising" : "; continuing mapping");
    }
  } else {
    loaded = std::make_unique<mapping::Slam2d>(options);
  }
  mapping::Slam2d& slam = *loaded;
  if (a.initial_pose.size() == 3) {
    slam.set_initial_pose(Rigid2d({a.initial_pose[0], a.initial_pose[1]}, a.initial_pose[2] * std::numbers::pi / 180.0));
  }
  const std::size_t n = a.max_scans ? std::min(*a.max_scans, log->scans.size()) : log->scans.size();
  // Continuing a loaded map: the log's scans after the last loaded one (by stamp).
  std::size_t first = 0;
  if (!a.load_state.empty() && !a.localize) {
    const std::vector<Time> loaded_stamps = slam.trajectory_stamps();
    while (!loaded_stamps.empty() && first < n && log->scans[first].scan.stamp <= loaded_stamps.back()) ++first;
  }
  std::size_t next_progress = n / 10;
  for (std::size_t i = first; i < n; ++i) {
    // Odometry by file order: the last genuine ODOM line before the scan (the reader has already put
    // the ODOM line repeating the reference pose aside).
    const std::size_t before = log->odometry_before_scan[i];
    const Rigid2d odometry = before == 0 ? Rigid2d::identity() : log->odometry[before - 1].pose;
    slam.add_scan(log->scans[i].scan, odometry);
    if (!a.quiet && i + 1 >= next_progress && i + 1 < n) {
      const mapping::Slam2dStatistics s = slam.statistics();
      fmt::print(stderr, "  {:5.1f} %  scans {}/{}  submaps {}  loop closures {}  {:.1f} s\n",
                 100.0 * static_cast<double>(i + 1) / static_cast<double>(n), i + 1, n, s.submaps, s.loop_closures,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
      next_progress += std::max<std::size_t>(1, n / 10);
    }
  }
  slam.finish();

  const std::vector<Rigid2d> poses = slam.trajectory();
  const std::vector<Time> stamps = slam.trajectory_stamps();
  mapping::Trajectory2d trajectory;
  trajectory.reserve(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) trajectory.push_back({stamps[i], poses[i]});
  if (Result<void> w = mapping::write_tum_trajectory_file(a.trajectory.string(), mapping::to_trajectory_3d(trajectory));
      !w) {
    fmt::print(stderr, "cairn map: {}\n", w.error().message);
    return 1;
  }
  if (!a.save_state.empty()) {
    if (Result<void> w = slam.save(a.save_state); !w) {
      fmt::print(stderr, "cairn map: {}\n", w.error().message);
      return 1;
    }
  }
  const mapping::Slam2dStatistics s = slam.statistics();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (!a.map_dir.empty()) {
    std::filesystem::create_directories(a.map_dir);
    const std::vector<mapping::SubmapView2d> submaps = slam.submaps();
    const mapping::MapImage2d image = mapping::render_map_image(submaps);
    if (Result<void> w = mapping::write_map_image(image, a.map_dir.string(), "map"); !w) {
      fmt::print(stderr, "cairn map: {}\n", w.error().message);
      return 1;
    }
    nlohmann::json j;
    j["log"] = a.log.string();
    j["profile"] = a.profile.string();
    j["slam_config"] = slam_path.string();
    j["scans"] = s.scans;
    j["matched_scans"] = s.matched_scans;
    j["wide_rotation_searches"] = s.wide_rotation_searches;
    j["wide_rotation_adopted"] = s.wide_rotation_adopted;
    j["scan_nodes"] = s.scan_nodes;
    j["submaps"] = s.submaps;
    j["finished_submaps"] = s.finished_submaps;
    j["search_jobs"] = s.search_jobs;
    j["connected_search_jobs"] = s.connected_search_jobs;
    j["loop_closures"] = s.loop_closures;
    j["optimizations"] = s.optimizations;
    j["matchers_built"] = s.matchers_built;
    j["search_time_s"] = s.search_time_s;
    j["optimization_time_s"] = s.optimization_time_s;
    j["local_matching_time_s"] = s.local_matching_time_s;
    j["local_insertion_time_s"] = s.local_insertion_time_s;
    j["deterministic"] = options.loop_closure.deterministic;
    j["loop_closure"] = options.loop_closure.enabled;
    j["localization"] = a.localize;
    j["relocalizations"] = s.relocalizations;
    j["wall_time_s"] = wall_s;
    j["cpu_time_s"] = cpu_seconds();
    j["peak_rss_mb"] = peak_rss_mb();
    j["map"] = {{"image", "map.pgm"}, {"width", image.width}, {"height", image.height},
                {"resolution_m", image.resolution_m}, {"origin_m", {image.origin_x_m, image.origin_y_m}},
                {"occupied_pixels", image.occupied}, {"free_pixels", image.free}};
    std::ofstream(a.map_dir / "summary.json") << j.dump(2) << "\n";
  }
  if (a.localize) {
    fmt::print("localised {} of {} scans against {} loaded submaps ({} relocalisations); wall {:.2f} s, CPU {:.2f} s\n",
               s.matched_scans, s.scans, s.submaps, s.relocalizations, wall_s, cpu_seconds());
    return 0;
  }
  fmt::print("mapped {} scans ({} matched, {} nodes): {} submaps, {} loop closures from {} searches, {} optimisations; "
             "wall {:.2f} s, CPU {:.2f} s, peak RSS {:.1f} MB\n",
             s.scans, s.matched_scans, s.scan_nodes, s.submaps, s.loop_closures, s.search_jobs, s.optimizations, wall_s,
             cpu_seconds(), peak_rss_mb());
  if (!a.quiet) {
    fmt::print(stderr,
               "cairn map: search {:.2f} s (summed over workers, {} matchers built, {} narrow searches), optimisation "
               "{:.2f} s, local matching {:.2f} s, insertion {:.2f} s\n",
               s.search_time_s, s.matchers_built, s.connected_search_jobs, s.optimization_time_s,
               s.local_matching_time_s, s.local_insertion_time_s);
  }
  return 0;
}

}  // namespace

void add_map_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("map", "Map offline: a 2D CARMEN log (plain or .gz) or a 3D MCAP raw recording; "
                                        "TUM trajectory, map, summary");
  auto a = std::make_shared<MapArguments>();
  cmd->add_option("log", a->log, "CARMEN log (FLASER / ROBOTLASER1 + ODOM, plain or gzip) or MCAP raw recording")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--profile", a->profile,
                  "Robot profile: a carmen_laser_log source for 2D logs (config/profiles/laser-2d.yaml), the profile "
                  "a recording was made with for MCAP (e.g. config/profiles/sim.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--slam-config", a->slam_config,
                  "SLAM parameters (default: <profile dir>/../slam2d/<profile name>.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--trajectory", a->trajectory, "Output TUM trajectory: one line per input scan, input order")
      ->required();
  cmd->add_option("--map-dir", a->map_dir, "Write map.pgm, map.yaml (map_server form) and summary.json here");
  cmd->add_option("--lockstep", a->lockstep,
                  "true: wait for searches and optimisation at every finished submap (reproducible); "
                  "false: background; default from the SLAM parameters");
  cmd->add_option("--threads", a->threads, "Constraint-search worker threads (default from the SLAM parameters)")
      ->check(CLI::Range(1U, 256U));
  cmd->add_flag("--no-loop-closure", a->no_loop_closure, "Local SLAM only (odometry + scan-to-submap matching)");
  cmd->add_flag("--quiet", a->quiet, "No progress lines");
  cmd->add_option("--save-state", a->save_state,
                  "Write the whole SLAM state (trajectory, submaps, pose graph) to this file after the run (3D: "
                  "implies --loop-closure)");
  auto* load = cmd->add_option("--load-state", a->load_state,
                               "Start from a state saved with --save-state; continues mapping with the scans (3D: sweeps) stamped "
                               "after the last saved one, unless --localize")
                   ->check(CLI::ExistingFile);
  auto* localize = cmd->add_flag("--localize", a->localize,
                "Localise the log / recording in the loaded map (frozen: no submaps added); trajectory = localised "
                "poses in the map's frame")
      ->needs(load);
  cmd->add_option("--initial-pose", a->initial_pose,
                  "--localize: guess of the start's pose in the map; 2D: X_M Y_M THETA_DEG of the first scan (default: "
                  "global search over every loaded submap); 3D: X_M Y_M YAW_DEG or X_M Y_M Z_M YAW_DEG of the "
                  "recording's odometry frame (default: global search over every loaded submap)")
      ->expected(3, 4)
      ->needs(localize);
  cmd->add_option("--max-scans", a->max_scans, "2D: process only the first N scans of the log")
      ->check(CLI::PositiveNumber);
  add_map_3d_options(*cmd, a->three_d);
  cmd->footer("The SLAM never reads the FLASER pose fields nor the ODOM line written right after each scan in the\n"
              "Radish corrected logs (both hold the reference solution). Odometry is associated to scans by file\n"
              "order. An MCAP raw recording is mapped in 3D by lidar-inertial odometry (--discrete, --duration-s,\n"
              "--sweep-poses apply to that mode only).");
  cmd->callback([a, &run] { run = [a] { return run_map(*a); }; });
}

}  // namespace cairn::cli
