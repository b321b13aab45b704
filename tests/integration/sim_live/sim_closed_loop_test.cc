// Closed loop (issue 5): the simulated robot is driven by cairnd. cairn-sim --live --drive commanded
// moves its tracks only as the CANopen RPDO target velocities cairnd writes into the tracks' candump
// pty say; cairnd's drive (profile drive:) turns rt/cmd_vel setpoints from cairn-station into those
// frames. The ground truth must show the robot standing until the operator drives, going straight
// then turning by the commanded amounts, and stopping after the setpoints end. DDS: runs inside its
// own network namespace with only lo (tests/netns-run).

#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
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

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kStation = fs::path(CAIRN_BINARY_DIR) / "tools/station/cairn-station";
const fs::path kCairnSim = CAIRN_SIM_BINARY;
const fs::path kScenario = fs::path(CAIRN_SOURCE_DIR) / "tools/sim/scenarios/ramps.yaml";  // 2 m flat ahead
const fs::path kDdsConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-loopback.xml";

struct Pose {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

std::vector<Pose> read_tum(const fs::path& file) {
  std::vector<Pose> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    Pose pose;
    double qx = 0, qy = 0, qz = 0, qw = 1;
    f >> pose.t >> pose.p.x() >> pose.p.y() >> pose.p.z() >> qx >> qy >> qz >> qw;
    pose.yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    out.push_back(pose);
  }
  return out;
}

const Pose& at(const std::vector<Pose>& poses, double t) {
  for (const Pose& p : poses) {
    if (p.t >= t) return p;
  }
  return poses.back();
}

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

TEST(SimClosedLoop, CairndDrivesTheSimulatedTracksFromOperatorSetpoints) {
  const fs::path dir = fresh_temp_dir("sim_closed_loop");
  const fs::path profile = dir / "sim-closed-loop.yaml";
  std::ofstream(profile) << cairn::testing::live_profile(
      dir, cairn::testing::free_udp_port(), cairn::testing::free_udp_port(),
      "dds: {enabled: true, config_file: " + kDdsConfig.string() +
          ", points_max_rate_hz: 1, map_points_period_s: 0}\n"
          "drive: {source: tracks, track_width_m: 0.5, max_track_speed_m_s: 1.0, deadman_timeout_s: 0.3}\n");

  ChildProcess sim({kCairnSim.string(), kScenario.string(), "--profile", profile.string(), "--duration", "30",
                    "--drive", "commanded", "--live", "--ground-truth", (dir / "gt.tum").string()},
                   {}, dir / "sim");
  ASSERT_TRUE(cairn::testing::wait_for_path(dir / "dev/imu", std::chrono::seconds(8)) &&
              cairn::testing::wait_for_path(dir / "dev/tracks", std::chrono::seconds(1)))
      << sim.stderr_text() << sim.stdout_text();
  ChildProcess cairnd({kCairnd.string(), "--config", profile.string(), "--no-map", "--output-dir",
                       (dir / "out").string()},
                      {}, dir / "cairnd");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_TRUE(cairnd.running()) << cairnd.stderr_text();

  const std::vector<std::string> station{kStation.string(), "--dds-config", kDdsConfig.string(), "--timeout-s", "15"};
  const auto drive = [&](const std::string& linear, const std::string& angular, const std::string& seconds,
                         const std::string& log) {
    std::vector<std::string> argv = station;
    for (const std::string& a : {std::string("drive"), std::string("--linear"), linear, std::string("--angular"), angular,
                                 std::string("--duration-s"), seconds}) {
      argv.push_back(a);
    }
    return cairn::testing::run_to_completion(argv, dir / log, std::chrono::seconds(30));
  };
  const double straight_from = now_s();
  ASSERT_EQ(drive("0.3", "0", "4", "straight"), 0) << read_file(dir / "straight.err");
  const double straight_to = now_s();
  ASSERT_EQ(drive("0", "0.5", "2", "turn"), 0) << read_file(dir / "turn.err");
  const double turn_to = now_s();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));

  cairnd.send_signal(SIGTERM);
  const auto cairnd_status = cairnd.wait_for(std::chrono::seconds(10));
  ASSERT_TRUE(cairnd_status.has_value()) << "cairnd did not stop on SIGTERM";
  EXPECT_EQ(*cairnd_status, 0) << cairnd.stderr_text();
  sim.send_signal(SIGTERM);
  const auto sim_status = sim.wait_for(std::chrono::seconds(5));
  ASSERT_TRUE(sim_status.has_value()) << "cairn-sim did not stop on SIGTERM";
  EXPECT_EQ(*sim_status, 0) << sim.stderr_text();

  // Ground truth on CLOCK_MONOTONIC, the clock of now_s().
  const std::vector<Pose> gt = read_tum(dir / "gt.tum");
  ASSERT_GT(gt.size(), 1000U);
  const Pose& start = gt.front();
  const Pose& before = at(gt, straight_from - 0.05);
  EXPECT_LT((before.p - start.p).head<2>().norm(), 1e-6) << "moved before the operator drove";
  // Straight: 0.3 m/s for 4 s (less the 0.15 s ramp up at 2 m/s^2). The station sent zeros before it
  // exited, and the next one starts driving only after its DDS discovery: the robot stands here.
  const Pose& after_straight = at(gt, straight_to);
  const Eigen::Vector2d straight = (after_straight.p - before.p).head<2>();
  std::printf("closed loop: straight %.3f m, heading %.4f rad\n", straight.norm(), after_straight.yaw - before.yaw);
  EXPECT_NEAR(straight.norm(), 1.2, 0.08);
  EXPECT_NEAR(straight.y(), 0.0, 0.02) << "drove straight ahead (yaw 0)";
  EXPECT_NEAR(after_straight.yaw - before.yaw, 0.0, 0.01);
  // Turn on the spot: 0.5 rad/s for 2 s.
  const Pose& after_turn = at(gt, turn_to + 0.5);
  std::printf("closed loop: turn %.3f rad, %.3f m\n", after_turn.yaw - after_straight.yaw,
              (after_turn.p - after_straight.p).head<2>().norm());
  EXPECT_NEAR(after_turn.yaw - after_straight.yaw, 1.0, 0.1);
  EXPECT_LT((after_turn.p - after_straight.p).head<2>().norm(), 0.03);
  // Standing again after the zeros.
  const Pose& end = gt.back();
  EXPECT_LT((end.p - after_turn.p).head<2>().norm(), 1e-3);
  EXPECT_NEAR(end.yaw, after_turn.yaw, 1e-3);

  const nlohmann::json s = nlohmann::json::parse(read_file(dir / "out/summary.json"));
  ASSERT_TRUE(s.contains("drive")) << s.dump(2);
  const nlohmann::json& d = s.at("drive");
  EXPECT_GE(d.at("setpoints").get<int>(), 50) << d.dump(2);
  EXPECT_EQ(d.at("send_errors").get<int>(), 0) << d.dump(2);
  EXPECT_GT(d.at("frames_sent").get<int>(), 2 * 200) << d.dump(2);
  EXPECT_EQ(d.at("last_left_m_s").get<double>(), 0.0) << "the last command is zero";
  EXPECT_GE(s.at("dds").at("velocity_commands").get<int>(), 55) << s.at("dds").dump(2);
  EXPECT_NE(sim.stdout_text().find("commanded drive:"), std::string::npos) << sim.stdout_text();
}

}  // namespace
}  // namespace cairn
