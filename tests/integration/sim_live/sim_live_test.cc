// Live bench: cairn-sim --live feeds cairnd over loopback UDP (VLP-16) and ptys (Xsens MTi, TI radar,
// and the CAN track encoders as a `candump -L` line stream, can.candump_stream) for 10 s, and cairnd's
// health monitor reports every simulated source alive at its expected rate (frames per second: MTData2
// messages, radar frames, CAN frames). cairnd also configures the simulated MTi at start-up
// (xsens.imu_rate_hz), which the simulator must acknowledge like an MTi-100 or cairnd gives up on the
// IMU. Only loopback and ptys are used (no DDS), so the test runs without a network namespace; the UDP
// ports are picked free.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process_runner.h"
#include "sim_live_profile.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;
using cairn::testing::ChildProcess;
using cairn::testing::fresh_temp_dir;
using cairn::testing::read_file;
using cairn::testing::free_udp_port;
using cairn::testing::kTrackFramesHz;
using cairn::testing::live_profile;
using cairn::testing::wait_for_path;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kCairnSim = CAIRN_SIM_BINARY;
const fs::path kScenario = fs::path(CAIRN_SOURCE_DIR) / "tools/sim/scenarios/ramps.yaml";  // IMU at 400 Hz

constexpr double kCairndRunS = 10.0;
constexpr double kRateTolerance = 0.15;

struct HealthLine {
  std::map<std::string, double> rate_hz;
  std::map<std::string, bool> dead;
};

// cairnd's debug health lines: "... ok | vlp16 754 Hz imu 400 Hz tracks 320 Hz radar 10 Hz | drops 0 | ...",
// a dead source with " DEAD" after its rate.
std::vector<HealthLine> health_lines(const std::string& log) {
  std::vector<HealthLine> out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    const auto drops = line.find(" | drops ");
    const auto first = line.find(" | ");
    if (drops == std::string::npos || first == drops) continue;
    std::istringstream sources(line.substr(first + 3, drops - first - 3));
    std::vector<std::string> tokens;
    for (std::string t; sources >> t;) tokens.push_back(t);
    HealthLine h;
    // Groups of "NAME RATE Hz", each optionally followed by DEAD.
    for (std::size_t i = 0; i + 2 < tokens.size(); i += 3) {
      const std::string& name = tokens[i];
      h.rate_hz[name] = std::stod(tokens[i + 1]);
      h.dead[name] = i + 3 < tokens.size() && tokens[i + 3] == "DEAD";
      if (h.dead[name]) ++i;
    }
    out.push_back(std::move(h));
  }
  return out;
}

TEST(SimLive, CairndReadsTheSimulatorOverLoopbackAndPtysWithEverySourceAliveAtItsRate) {
  const fs::path dir = fresh_temp_dir("sim_live");
  const fs::path profile = dir / "sim-live-test.yaml";
  std::ofstream(profile) << live_profile(dir, free_udp_port(), free_udp_port());

  ChildProcess sim({kCairnSim.string(), kScenario.string(), "--profile", profile.string(), "--duration", "14",
                    "--live", "--ground-truth", (dir / "gt.tum").string()},
                   {}, dir / "sim");
  // The ptys are published once the simulator is ready to send.
  ASSERT_TRUE(wait_for_path(dir / "dev/imu", std::chrono::seconds(8)) &&
              wait_for_path(dir / "dev/radar", std::chrono::seconds(1)) &&
              wait_for_path(dir / "dev/tracks", std::chrono::seconds(1)))
      << sim.stderr_text() << sim.stdout_text();
  const double gt_expected_start_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();

  ChildProcess cairnd({kCairnd.string(), "--config", profile.string(), "--no-map", "--log-level", "debug",
                       "--output-dir", (dir / "out").string()},
                      {}, dir / "cairnd");
  std::this_thread::sleep_for(std::chrono::duration<double>(kCairndRunS));
  ASSERT_TRUE(cairnd.running()) << cairnd.stderr_text();
  cairnd.send_signal(SIGTERM);
  const auto cairnd_status = cairnd.wait_for(std::chrono::seconds(5));
  ASSERT_TRUE(cairnd_status.has_value()) << "cairnd did not stop on SIGTERM";
  EXPECT_EQ(*cairnd_status, 0) << cairnd.stderr_text();
  // The simulator is still inside its 14 s: SIGTERM must stop it cleanly and write the ground truth.
  ASSERT_TRUE(sim.running()) << sim.stderr_text();
  sim.send_signal(SIGTERM);
  const auto sim_status = sim.wait_for(std::chrono::seconds(3));
  ASSERT_TRUE(sim_status.has_value()) << "cairn-sim did not stop on SIGTERM";
  EXPECT_EQ(*sim_status, 0) << sim.stderr_text();
  EXPECT_FALSE(fs::exists(dir / "dev/imu")) << "the simulator leaves its pty symlinks behind";
  EXPECT_FALSE(fs::exists(dir / "dev/tracks")) << "the simulator leaves its candump pty symlink behind";

  const std::string log = cairnd.stderr_text();
  EXPECT_NE(log.find("Xsens configured for 400 Hz"), std::string::npos) << log;
  const std::vector<HealthLine> lines = health_lines(log);
  // One line per 0.5 s; the first second is start-up (the pty's first reads may hold a burst).
  ASSERT_GE(lines.size(), 16U) << log;
  // Every source alive in every health line, and at its expected rate over the run. The health
  // monitor's rate counts frames: datagrams for UDP, one slot per CAN frame for the candump stream,
  // decoded frames for serial (a read() chunk may hold part of a frame or several).
  const std::map<std::string, double> expected_hz{
      {"vlp16", 754.0}, {"imu", 400.0}, {"tracks", kTrackFramesHz}, {"radar", 10.0}};
  for (const auto& [name, rate] : expected_hz) {
    double sum = 0.0;
    for (std::size_t i = 2; i < lines.size(); ++i) {
      ASSERT_TRUE(lines[i].rate_hz.contains(name)) << "health line " << i << " has no source " << name;
      EXPECT_FALSE(lines[i].dead.at(name)) << name << " dead in health line " << i;
      sum += lines[i].rate_hz.at(name);
    }
    const double mean = sum / static_cast<double>(lines.size() - 2);
    std::printf("health monitor: %s %.1f Hz (expected %.0f) over %zu periods\n", name.c_str(), mean, rate,
                lines.size() - 2);
    EXPECT_NEAR(mean, rate, kRateTolerance * rate) << name << " measured by the health monitor over "
                                                   << lines.size() - 2 << " periods";
  }

  const nlohmann::json s = nlohmann::json::parse(read_file(dir / "out/summary.json"));
  EXPECT_EQ(s.at("mode"), "live");
  EXPECT_FALSE(s.contains("unavailable_sources")) << s.dump(2);
  // What arrived also decodes: VLP-16 packets without errors, MTi samples, radar frames and the
  // track encoders' CANopen frames (samples at the SYNC rate, both nodes operational).
  const nlohmann::json& lidar = s.at("lidar").at("decode.vlp16");
  EXPECT_GT(lidar.at("packets").get<double>(), 0.9 * 754 * kCairndRunS) << lidar.dump(2);
  EXPECT_EQ(lidar.at("decode_errors").get<int>(), 0) << lidar.dump(2);
  const nlohmann::json& imu = s.at("imu").at("decode.imu");
  EXPECT_GT(imu.at("samples").get<double>(), 0.9 * 400 * kCairndRunS) << imu.dump(2);
  EXPECT_EQ(imu.at("decode_errors").get<int>(), 0) << imu.dump(2);
  const nlohmann::json& radar = s.at("radar").at("decode.radar");
  EXPECT_GT(radar.at("frames").get<double>(), 0.9 * 10 * kCairndRunS) << radar.dump(2);
  EXPECT_EQ(radar.at("decode_errors").get<int>(), 0) << radar.dump(2);
  const nlohmann::json& track_source = s.at("sources").at("tracks");
  EXPECT_EQ(track_source.at("malformed").get<int>(), 0) << track_source.dump(2);
  const nlohmann::json& tracks = s.at("track_encoders").at("decode.tracks");
  EXPECT_GT(tracks.at("frames").get<double>(), 0.9 * kTrackFramesHz * kCairndRunS) << tracks.dump(2);
  EXPECT_GT(tracks.at("samples").get<double>(), 0.9 * 100 * kCairndRunS) << tracks.dump(2);
  EXPECT_EQ(tracks.at("decode_errors").get<int>(), 0) << tracks.dump(2);
  EXPECT_TRUE(tracks.at("all_operational").get<bool>()) << tracks.dump(2);
  // Decoded measurement rates of the serial devices, first to last sample.
  const std::map<std::string, double> serial_rates{{"imu", 400.0}, {"radar", 10.0}};
  for (const auto& [name, rate] : serial_rates) {
    const nlohmann::json& m = s.at("measurements").at(name);
    EXPECT_GT(m.at("span_s").get<double>(), kCairndRunS - 2.0) << m.dump(2);
    EXPECT_NEAR(m.at("rate_hz").get<double>(), rate, kRateTolerance * rate) << name << ": " << m.dump(2);
  }

  // Ground truth on CLOCK_MONOTONIC (steady_clock): it starts when the simulator started sending.
  std::ifstream gt(dir / "gt.tum");
  std::string first_pose;
  while (std::getline(gt, first_pose) && first_pose.starts_with("#")) {
  }
  ASSERT_FALSE(first_pose.empty()) << "no pose in the ground truth";
  const double t0 = std::stod(first_pose);
  EXPECT_NEAR(t0, gt_expected_start_s, 1.0);
}

}  // namespace
}  // namespace cairn
