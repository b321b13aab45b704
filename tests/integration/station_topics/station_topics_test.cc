// `cairn-station topics` against a live cairnd: while cairnd replays a simulated room recording at
// recorded speed (10 Hz VLP-16 sweeps of ~0.7 MB, status every 0.5 s, map every 1 s), the station lists
// every topic with the QoS cairnd offers and the rate and bandwidth it measured by subscribing.
// ctest runs this binary inside tests/netns-run (a network namespace with only lo, multicast on); the
// test refuses to start DDS if it sees any other interface.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../../support/loopback_namespace.h"
#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools/cli/cairn";
const fs::path kStation = fs::path(CAIRN_BINARY_DIR) / "tools/station/cairn-station";
const fs::path kLidarProfile = fs::path(CAIRN_SOURCE_DIR) / "tests/integration/daemon/profiles/lidar-only.yaml";
const fs::path kLoopbackConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-loopback.xml";

// The lidar test profile plus a dds section: loopback Cyclone, status at 2 Hz, map at 1 Hz.
fs::path write_dds_profile(const fs::path& dir) {
  const fs::path p = dir / "dds-lidar.yaml";
  std::ofstream out(p);
  out << read_file(kLidarProfile) << "dds:\n  enabled: true\n  domain_id: 0\n  config_file: " << kLoopbackConfig.string()
      << "\n  status_period_s: 0.5\n  map_points_period_s: 1.0\n";
  return p;
}

const json& entry(const json& listed, const std::string& topic) {
  for (const json& j : listed) {
    if (j.at("topic") == topic) return j;
  }
  static const json kMissing;
  ADD_FAILURE() << topic << " not listed in " << listed.dump(2);
  return kMissing;
}

TEST(StationTopics, ReportsTheRatesAndQosOfWhatCairndPublishes) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("station-topics");
  // Long enough that cairnd is still publishing sweeps through discovery (3 s) and measurement (3 s).
  const fs::path recording = dir / "room.mcap";
  ASSERT_EQ(run_to_completion({kCairn.string(), "simulate", "vlp16-room", "--profile", kLidarProfile.string(), "-o",
                               recording.string(), "--duration-s", "16"},
                              dir / "simulate"),
            0);
  // Default --rate 1: the replay runs at recorded speed, so the sweeps go out at the lidar's 10 Hz.
  ChildProcess cairnd({kCairnd.string(), "--config", write_dds_profile(dir).string(), "--replay", recording.string(),
                       "--output-dir", (dir / "out").string()},
                      {}, dir / "cairnd");
  std::this_thread::sleep_for(1500ms);  // cairnd is up and publishing
  ASSERT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "3", "topics",
                               "--measure-s", "3", "--json"},
                              dir / "station-json", 60s),
            0)
      << read_file(dir / "station-json.err");
  // The table, with a short measurement.
  ASSERT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "2", "topics",
                               "--measure-s", "1"},
                              dir / "station-table", 60s),
            0);
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();

  const json listed = json::parse(read_file(dir / "station-json.out"));
  ASSERT_TRUE(listed.is_array());

  const json& points = entry(listed, "/points");
  ASSERT_TRUE(points.is_object());
  EXPECT_EQ(points["type"], "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(points["writers"], 1);
  EXPECT_EQ(points["reliability"], "best_effort");
  EXPECT_EQ(points["durability"], "volatile");
  EXPECT_NEAR(points["rate_hz"].get<double>(), 10.0, 3.0) << points.dump();
  // ~0.7 MB per sweep at 10 Hz.
  EXPECT_GT(points["bytes_per_s"].get<double>(), 1e6) << points.dump();
  const double sweep_bytes = points["bytes_per_s"].get<double>() / points["rate_hz"].get<double>();
  EXPECT_GT(sweep_bytes, 3e5);
  EXPECT_LT(sweep_bytes, 2e6);

  const json& status = entry(listed, "/cairn/status");
  ASSERT_TRUE(status.is_object());
  EXPECT_EQ(status["type"], "cairn_msgs::msg::dds_::Status_");
  EXPECT_EQ(status["reliability"], "reliable");
  EXPECT_NEAR(status["rate_hz"].get<double>(), 2.0, 0.6) << status.dump();
  EXPECT_GT(status["bytes_per_s"].get<double>(), 0.0);
  EXPECT_LT(status["bytes_per_s"].get<double>(), 1e5);  // a few hundred bytes, twice a second

  for (const char* latched : {"/tf_static", "/map/points"}) {
    const json& t = entry(listed, latched);
    ASSERT_TRUE(t.is_object());
    EXPECT_EQ(t["reliability"], "reliable") << latched;
    EXPECT_EQ(t["durability"], "transient_local") << latched;
    EXPECT_TRUE(t["rate_hz"].is_number()) << latched << ": a known type is measured";
  }
  // tf_static is written once, at start-up: its latched history is not traffic of the window.
  EXPECT_EQ(entry(listed, "/tf_static")["type"], "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(entry(listed, "/tf_static")["samples"], 0);
  EXPECT_EQ(entry(listed, "/tf_static")["rate_hz"], 0.0);
  // The map is republished about every second (2 or 3 in a 3 s window in manual runs).
  const json& map = entry(listed, "/map/points");
  EXPECT_GT(map["rate_hz"].get<double>(), 0.3) << map.dump();
  EXPECT_LT(map["rate_hz"].get<double>(), 1.5) << map.dump();

  const std::string table = read_file(dir / "station-table.out");
  bool saw_points = false;
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("/points ")) continue;
    saw_points = true;
    EXPECT_NE(line.find("best_effort volatile"), std::string::npos) << line;
    EXPECT_NE(line.find(" Hz"), std::string::npos) << line;
    EXPECT_NE(line.find(" MB/s"), std::string::npos) << line;
  }
  EXPECT_TRUE(saw_points) << table;
}

}  // namespace
}  // namespace cairn::testing
