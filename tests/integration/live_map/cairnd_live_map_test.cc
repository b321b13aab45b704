// cairnd's live map follows the loop-closure optimisations (mapping_stage.h, live_world_map.h): a
// lockstep replay of the first 50 s of the simulated loops course (where loop closures are found, see
// loop_closure_3d_test.cc) with the DDS outlet as the mapping stage's observer re-assembles the live map
// after optimisations, and map.ply is still the final assembly: byte-identical to a replay without an
// observer (no DDS), whose live map is never re-assembled.

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../../support/loopback_namespace.h"
#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = CAIRN_SOURCE_DIR;
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";

// sim.yaml with loop closure on, submaps of 8 sweeps (a finished submap every ~4 s, so the 50 s find
// loop closures) and `extra` appended (a dds section or nothing).
fs::path write_profile(const fs::path& dir, const std::string& name, const std::string& extra) {
  std::string text = read_file(kSource / "config/profiles/sim.yaml");
  const std::string loop_closure = "loop_closure:\n  enabled: false\n";
  const std::size_t at = text.find(loop_closure);
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return {};
  text.replace(at, loop_closure.size(), "loop_closure:\n  enabled: true\n  live_map_period_s: 0\n");
  const std::string odometry = "odometry:\n";
  const std::size_t odometry_at = text.find(odometry);
  EXPECT_NE(odometry_at, std::string::npos);
  if (odometry_at == std::string::npos) return {};
  text.insert(odometry_at + odometry.size(), "  submap_insertions: 8\n");
  const fs::path profile = dir / (name + ".yaml");
  std::ofstream(profile) << text << extra;
  return profile;
}

int replay(const fs::path& dir, const std::string& run, const fs::path& profile, const fs::path& recording) {
  const fs::path out = dir / run;
  fs::create_directories(out);
  return run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay", recording.string(), "--lockstep",
                            "--output-dir", out.string()},
                           out / "cairnd");
}

// The count in cairnd's "live map: N re-assemblies" line at shutdown; 0 without one.
int live_map_reassemblies(const std::string& log) {
  std::smatch m;
  static const std::regex kLine("live map: ([0-9]+) re-assemblies");
  return std::regex_search(log, m, kLine) ? std::stoi(m[1].str()) : 0;
}

TEST(CairndLiveMap, ReassemblesTheLiveMapAfterOptimisationsAndKeepsTheFinalMap) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("cairnd_live_map");
  const fs::path recording = dir / "loops.mcap";
  ASSERT_EQ(run_to_completion({CAIRN_SIM_BINARY, (kSource / "tools/sim/scenarios/loops-900m.yaml").string(), "--seed",
                               "1", "--duration", "50", "--record", recording.string(), "--ground-truth",
                               (dir / "loops.tum").string()},
                              dir / "sim"),
            0);
  const std::string dds = "\ndds:\n  enabled: true\n  domain_id: 0\n  config_file: " +
                          (kSource / "config/dds/cyclonedds-loopback.xml").string() + "\n  map_points_period_s: 1.0\n";
  ASSERT_EQ(replay(dir, "observed", write_profile(dir, "observed", dds), recording), 0)
      << read_file(dir / "observed" / "cairnd.err");
  ASSERT_EQ(replay(dir, "unobserved", write_profile(dir, "unobserved", ""), recording), 0)
      << read_file(dir / "unobserved" / "cairnd.err");

  const std::string observed_log = read_file(dir / "observed" / "cairnd.err") + read_file(dir / "observed" / "cairnd.out");
  const std::string unobserved_log =
      read_file(dir / "unobserved" / "cairnd.err") + read_file(dir / "unobserved" / "cairnd.out");
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir / "observed" / "summary.json"));
  ASSERT_GE(summary["loop_closure"]["optimizations"].get<int>(), 1) << "no optimisation to follow";
  EXPECT_GE(live_map_reassemblies(observed_log), 1) << observed_log;
  EXPECT_EQ(live_map_reassemblies(unobserved_log), 0);

  const std::string observed_map = read_file(dir / "observed" / "map.ply");
  ASSERT_GT(observed_map.size(), 1000U);
  EXPECT_TRUE(observed_map == read_file(dir / "unobserved" / "map.ply")) << "map.ply differs";
  EXPECT_EQ(read_file(dir / "observed" / "trajectory_optimized.tum"),
            read_file(dir / "unobserved" / "trajectory_optimized.tum"));
}

}  // namespace
}  // namespace cairn::testing
