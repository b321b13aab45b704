// cairnd saves and loads the 3D SLAM state (loop_closure.save_state / load_state / localize): a lockstep
// replay of the first 30 s of the simulated loops-900m course with loop closure on small submaps (so
// several finish) writes the state at shutdown, and it loads with the sweeps and submaps the run's
// summary reports; a second cairnd loads it with localize and an initial pose 0.5 m / 4 deg off and
// replays the first 24 s of the same course (what the finished submaps cover, as localization_3d_test
// does offline): sweeps are matched against the map, the start offset is gone (its optimised poses lie
// on the mapped ones) and the trajectory follows the ground truth; a third, with no initial pose, is placed
// by the global search and lies on the mapped poses too. A corrupt or missing state file
// stops start-up with a message naming it; the command-line overrides (--load-state, --localize) do the
// same as the profile's keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "process_runner.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;
using cairn::testing::fresh_temp_dir;
using cairn::testing::read_file;
using cairn::testing::run_to_completion;

const fs::path kSource = CAIRN_SOURCE_DIR;
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";

// Bounds with margin over the offline localisation test (localization_3d_test.cc).
constexpr double kWorstToMapM = 0.25;
constexpr double kAteRmseBoundM = 0.15;

// sim.yaml with loop closure on, submaps of 8 sweeps and `state_keys` added to its loop_closure section.
fs::path write_profile(const fs::path& dir, const std::string& name, const std::string& state_keys) {
  std::string text = read_file(kSource / "config/profiles/sim.yaml");
  const std::string loop_closure = "loop_closure:\n  enabled: false\n";
  const std::size_t at = text.find(loop_closure);
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return {};
  text.replace(at, loop_closure.size(), "loop_closure:\n  enabled: true\n" + state_keys);
  const std::string odometry = "odometry:\n";
  const std::size_t odometry_at = text.find(odometry);
  EXPECT_NE(odometry_at, std::string::npos);
  if (odometry_at == std::string::npos) return {};
  text.insert(odometry_at + odometry.size(), "  submap_insertions: 8\n");  // a finished submap every ~4 s
  const fs::path profile = dir / (name + ".yaml");
  std::ofstream(profile) << text;
  return profile;
}

void simulate(const fs::path& dir, const std::string& name, const char* duration_s) {
  ASSERT_EQ(run_to_completion({CAIRN_SIM_BINARY, (kSource / "tools/sim/scenarios/loops-900m.yaml").string(), "--seed",
                               "1", "--duration", duration_s, "--record", (dir / (name + ".mcap")).string(),
                               "--ground-truth", (dir / (name + ".tum")).string()},
                              dir / ("sim-" + name)),
            0);
}

// Exit status of a lockstep replay of `recording` with `profile`; outputs in dir/run.
int replay(const fs::path& dir, const std::string& run, const fs::path& profile, const fs::path& recording,
           const std::vector<std::string>& extra = {}) {
  const fs::path out = dir / run;
  fs::create_directories(out);
  std::vector<std::string> argv{kCairnd.string(), "--config", profile.string(), "--replay", recording.string(),
                                "--lockstep", "--output-dir", out.string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return run_to_completion(argv, out / "cairnd");
}

std::string log_of(const fs::path& dir, const std::string& run) {
  return read_file(dir / run / "cairnd.err") + read_file(dir / run / "cairnd.out");
}

mapping::Trajectory3d read_trajectory(const fs::path& path) {
  const Result<mapping::Trajectory3d> t = mapping::read_tum_trajectory_file(path.string());
  EXPECT_TRUE(t.ok()) << t.error().message;
  return t.ok() ? *t : mapping::Trajectory3d{};
}

// Largest distance of a pose to the mapped pose of the same sweep (same stamp within 5 ms); `compared`
// receives how many poses had one.
double worst_distance_to_mapped(const mapping::Trajectory3d& poses, const mapping::Trajectory3d& mapped,
                                std::size_t& compared) {
  double worst_m = 0.0;
  compared = 0;
  for (const mapping::StampedPose3d& p : poses) {
    const auto q = std::find_if(mapped.begin(), mapped.end(), [&](const mapping::StampedPose3d& m) {
      return std::abs((m.stamp - p.stamp).to_seconds()) < 0.005;
    });
    if (q == mapped.end()) continue;
    ++compared;
    worst_m = std::max(worst_m, (q->T_world_sensor.translation() - p.T_world_sensor.translation()).norm());
  }
  return worst_m;
}

TEST(CairndState, SavesTheStateAtShutdownAndLocalisesALaterRunInIt) {
  const fs::path dir = fresh_temp_dir("cairnd_state");
  ASSERT_NO_FATAL_FAILURE(simulate(dir, "map", "30"));
  ASSERT_NO_FATAL_FAILURE(simulate(dir, "localize", "24"));

  // Relative: the state file lands beside the profile.
  const fs::path map_profile = write_profile(dir, "map-profile", "  save_state: loops.state\n");
  ASSERT_EQ(replay(dir, "map", map_profile, dir / "map.mcap"), 0) << read_file(dir / "map" / "cairnd.err");
  const fs::path state_file = dir / "loops.state";
  ASSERT_TRUE(fs::exists(state_file));
  const nlohmann::json mapped = nlohmann::json::parse(read_file(dir / "map" / "summary.json"));
  ASSERT_TRUE(mapped.contains("loop_closure")) << mapped.dump(2);
  const auto& mapped_lc = mapped["loop_closure"];
  EXPECT_EQ(mapped_lc["state"]["saved"].get<std::string>(), state_file.string());
  EXPECT_EQ(mapped_lc["state"]["save_errors"].get<int>(), 0);
  EXPECT_EQ(mapped_lc["state"]["saved_bytes"].get<std::uintmax_t>(), fs::file_size(state_file));
  EXPECT_EQ(mapped_lc["state"]["mode"].get<std::string>(), "new");

  const daemon::RobotProfile profile = daemon::load_robot_profile(map_profile);
  Result<std::unique_ptr<mapping::GlobalSlam3d>> loaded =
      mapping::GlobalSlam3d::load(state_file, daemon::global_slam_3d_options(profile.loop_closure));
  ASSERT_TRUE(loaded) << loaded.error().message;
  const mapping::GlobalSlam3dStatistics saved = (*loaded)->statistics();
  EXPECT_EQ(saved.loaded_sweeps, mapped_lc["sweeps"].get<std::size_t>());
  EXPECT_EQ(saved.submaps, mapped_lc["submaps"].get<std::size_t>());
  EXPECT_GE(saved.finished_submaps, 3U);
  const mapping::Trajectory3d mapped_poses = read_trajectory(dir / "map" / "trajectory_optimized.tum");
  EXPECT_EQ(mapped_poses.size(), saved.loaded_sweeps);

  const fs::path localize_profile = write_profile(
      dir, "localize-profile", "  load_state: loops.state\n  localize: true\n  initial_pose: [0.4, -0.3, 0, 4]\n");
  ASSERT_EQ(replay(dir, "localize", localize_profile, dir / "localize.mcap"), 0)
      << read_file(dir / "localize" / "cairnd.err");
  const nlohmann::json localised = nlohmann::json::parse(read_file(dir / "localize" / "summary.json"));
  ASSERT_TRUE(localised.contains("loop_closure")) << localised.dump(2);
  const auto& lc = localised["loop_closure"];
  EXPECT_EQ(lc["state"]["mode"].get<std::string>(), "localization");
  EXPECT_EQ(lc["state"]["loaded"].get<std::string>(), state_file.string());
  EXPECT_EQ(lc["loaded_sweeps"].get<std::size_t>(), saved.loaded_sweeps);
  EXPECT_GT(lc["localization_matched_sweeps"].get<int>(), 0);
  const mapping::Trajectory3d poses = read_trajectory(dir / "localize" / "trajectory_optimized.tum");
  ASSERT_GT(poses.size(), 15U);
  EXPECT_EQ(poses.size(), lc["localization_sweeps"].get<std::size_t>());

  // The same course, so the same sweep stamps: each localised pose must lie on the mapped one.
  std::size_t compared = 0;
  const double worst_to_map_m = worst_distance_to_mapped(poses, mapped_poses, compared);
  EXPECT_GE(compared + 2, poses.size());

  const mapping::Trajectory3d reference = read_trajectory(dir / "localize.tum");
  mapping::AbsoluteTrajectoryErrorOptions ate;
  ate.association.mode = mapping::TrajectoryAssociation::kByStamp;
  ate.alignment = mapping::AlignmentKind::kSe3;
  const Result<mapping::AbsoluteTrajectoryError> e = mapping::absolute_trajectory_error(poses, reference, ate);
  ASSERT_TRUE(e.ok()) << e.error().message;
  std::printf("state of %zu sweeps, %zu submaps (%zu finished): %ju bytes, save %.3f s, load %.3f s; %zu sweeps localised, %d searched, %d matched, %d "
              "relocalisations; worst distance to the mapped poses %.3f m over %zu; ATE rmse %.3f m\n",
              saved.loaded_sweeps, saved.submaps, saved.finished_submaps,
              static_cast<std::uintmax_t>(fs::file_size(state_file)), mapped_lc["state"]["save_s"].get<double>(),
              lc["state"]["load_s"].get<double>(), poses.size(), lc["localization_searched_sweeps"].get<int>(),
              lc["localization_matched_sweeps"].get<int>(), lc["relocalizations"].get<int>(), worst_to_map_m, compared,
              e->translation_m.rmse);
  EXPECT_LT(worst_to_map_m, kWorstToMapM);  // the 0.5 m / 4 deg start offset is gone
  EXPECT_LT(e->translation_m.rmse, kAteRmseBoundM);

  // No initial pose: the global search over the loaded submaps places the start (two consecutive
  // searches must agree), and every pose then lies on the mapped one as above.
  const fs::path global_profile =
      write_profile(dir, "global-profile", "  load_state: loops.state\n  localize: true\n");
  ASSERT_EQ(replay(dir, "global", global_profile, dir / "localize.mcap"), 0) << read_file(dir / "global" / "cairnd.err");
  const nlohmann::json global_summary = nlohmann::json::parse(read_file(dir / "global" / "summary.json"));
  ASSERT_TRUE(global_summary.contains("loop_closure")) << global_summary.dump(2);
  const auto& g = global_summary["loop_closure"];
  EXPECT_GE(g["global_searches"].get<int>(), 2);
  EXPECT_EQ(g["global_fixes"].get<int>(), 1);
  const mapping::Trajectory3d global_poses = read_trajectory(dir / "global" / "trajectory_optimized.tum");
  ASSERT_GT(global_poses.size(), 15U);
  std::size_t compared_global = 0;
  const double worst_global_m = worst_distance_to_mapped(global_poses, mapped_poses, compared_global);
  std::printf("global start: %d searches, %d fixes, %.2f CPU-s; worst distance to the mapped poses %.3f m over %zu\n",
              g["global_searches"].get<int>(), g["global_fixes"].get<int>(), g["global_search_cpu_s"].get<double>(),
              worst_global_m, compared_global);
  EXPECT_GE(compared_global + 2, global_poses.size());
  EXPECT_LT(worst_global_m, kWorstToMapM);

  // Continuing the map (--load-state on the command line, no localize) with a replay of the course's
  // first 4 s: every sweep is already in the loaded graph, so none is added and the outputs are the
  // loaded map's.
  ASSERT_NO_FATAL_FAILURE(simulate(dir, "start", "4"));
  ASSERT_EQ(replay(dir, "continue", kSource / "config/profiles/sim.yaml", dir / "start.mcap",
                   {"--load-state", state_file.string()}),
            0)
      << log_of(dir, "continue");
  const nlohmann::json continued = nlohmann::json::parse(read_file(dir / "continue" / "summary.json"));
  ASSERT_TRUE(continued.contains("loop_closure")) << continued.dump(2);
  EXPECT_EQ(continued["loop_closure"]["state"]["mode"].get<std::string>(), "continued");
  EXPECT_EQ(continued["loop_closure"]["sweeps"].get<std::size_t>(), saved.loaded_sweeps);
  EXPECT_GT(continued["map"]["sweeps_at_odometry_pose"].get<int>(), 0);
  EXPECT_EQ(continued["loop_closure"]["state"]["skipped_sweeps"].get<int>(),
            continued["map"]["sweeps_at_odometry_pose"].get<int>());
  EXPECT_EQ(read_trajectory(dir / "continue" / "trajectory_optimized.tum").size(), saved.loaded_sweeps);
  fs::remove_all(dir);
}

// Start-up stops before anything runs: exit 1, and the log names the file.
TEST(CairndState, ACorruptOrMissingStateFileStopsStartUpNamingIt) {
  const fs::path dir = fresh_temp_dir("cairnd_state_corrupt");
  ASSERT_NO_FATAL_FAILURE(simulate(dir, "short", "2"));
  const fs::path corrupt = dir / "corrupt.state";
  std::ofstream(corrupt) << "this is not a cairn 3D SLAM state\n";
  const fs::path corrupt_profile = write_profile(dir, "corrupt-profile", "  load_state: corrupt.state\n");
  EXPECT_EQ(replay(dir, "corrupt", corrupt_profile, dir / "short.mcap"), 1);
  const std::string corrupt_log = log_of(dir, "corrupt");
  EXPECT_NE(corrupt_log.find(corrupt.string()), std::string::npos) << corrupt_log;
  EXPECT_FALSE(fs::exists(dir / "corrupt" / "summary.json"));

  const fs::path missing_profile =
      write_profile(dir, "missing-profile", "  load_state: nowhere.state\n  localize: true\n");
  EXPECT_EQ(replay(dir, "missing", missing_profile, dir / "short.mcap"), 1);
  const std::string missing_log = log_of(dir, "missing");
  EXPECT_NE(missing_log.find((dir / "nowhere.state").string()), std::string::npos) << missing_log;

  // The command-line overrides turn loop closure on in a profile that has it off.
  const fs::path sim = kSource / "config/profiles/sim.yaml";
  EXPECT_EQ(replay(dir, "cli", sim, dir / "short.mcap", {"--load-state", corrupt.string(), "--localize"}), 1);
  const std::string cli_log = log_of(dir, "cli");
  EXPECT_NE(cli_log.find(corrupt.string()), std::string::npos) << cli_log;
  EXPECT_EQ(replay(dir, "cli-no-map", sim, dir / "short.mcap", {"--localize"}), 1);
  const std::string no_map_log = log_of(dir, "cli-no-map");
  EXPECT_NE(no_map_log.find("--localize"), std::string::npos) << no_map_log;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn
