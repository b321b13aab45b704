// cairnd decodes a simulated Ouster OS0-128 recording (tools/sim/scenarios/ouster-room.yaml, read with
// config/profiles/sim-ouster.yaml) in a lockstep replay: every packet accepted, no decode errors, one
// complete frame per 100 ms, and the OS0 IMU's 100 samples per second.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"

namespace cairn::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kSource(CAIRN_SOURCE_DIR);
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(OusterReplay, CairndDecodesASimulatedOs0RecordingWithoutErrors) {
  ASSERT_TRUE(fs::exists(kCairnd)) << kCairnd;
  const fs::path dir = fs::temp_directory_path() / ("cairn_ouster_replay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Scenario scenario = load_scenario(kSource / "tools/sim/scenarios/ouster-room.yaml");
  ASSERT_TRUE(scenario.ouster.enabled);
  SimulationOptions options;
  options.duration_s = 1.0;
  Simulation sim(scenario, options);
  const fs::path recording = dir / "room.mcap";
  const RunStats stats = sim.record(recording);
  const auto data = sim.streams().find_by_topic("/os0/data");
  ASSERT_TRUE(data.has_value());
  EXPECT_EQ(stats.messages_per_stream[*data], 640U);  // 10 frames x 1024 columns / 16 per packet

  const std::string command = kCairnd.string() + " --config " + (kSource / "config/profiles/sim-ouster.yaml").string() +
                              " --replay " + recording.string() + " --lockstep --no-map --output-dir " +
                              (dir / "out").string() + " > " + (dir / "cairnd.log").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_text(dir / "cairnd.log");
  const nlohmann::json summary = nlohmann::json::parse(read_text(dir / "out/summary.json"));
  ASSERT_TRUE(summary.contains("lidar")) << summary.dump(2);
  ASSERT_TRUE(summary["lidar"].contains("decode.os0")) << summary["lidar"].dump(2);
  const nlohmann::json& os0 = summary["lidar"]["decode.os0"];
  EXPECT_EQ(os0["packets"].get<int>(), 640) << os0.dump(2);
  EXPECT_EQ(os0["decode_errors"].get<int>(), 0) << os0.dump(2);
  EXPECT_EQ(os0["frames"].get<int>(), 10) << os0.dump(2);
  EXPECT_EQ(os0["incomplete_frames"].get<int>(), 0) << os0.dump(2);
  // A closed hall: nearly every one of the 128 x 1024 beams per frame returns.
  EXPECT_GT(os0["points_kept"].get<double>(), 0.9 * 10 * 128 * 1024) << os0.dump(2);
  // The OS0's IMU (its own source, LEGACY packets): every sample decoded, gravity at rest.
  ASSERT_TRUE(summary["imu"].contains("decode.os0_imu")) << summary["imu"].dump(2);
  const nlohmann::json& imu = summary["imu"]["decode.os0_imu"];
  EXPECT_EQ(imu["samples"].get<int>(), 100) << imu.dump(2);
  EXPECT_EQ(imu["decode_errors"].get<int>(), 0) << imu.dump(2);
  EXPECT_NEAR(imu["acceleration_norm_m_s2"]["mean"].get<double>(), 9.81, 0.05) << imu.dump(2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn::sim
