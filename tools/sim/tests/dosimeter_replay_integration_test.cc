// cairnd decodes a simulated bGeigie (DosimeterStage): the robot stands 1 m from a 50 µSv/h-at-1-m
// source for 71 s; the replay gives a reading every 5 s, the device's CPM valid from the 12th, and a
// dose rate within the Poisson noise of 50.1 µSv/h (source + background).

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"

namespace cairn::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(DosimeterReplay, CairndDecodesTheSimulatedDoseRate) {
  ASSERT_TRUE(fs::exists(kCairnd)) << kCairnd;
  const fs::path dir = fs::temp_directory_path() / ("cairn_dosimeter_replay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "robot.yaml") << "description: \"a dosimeter alone\"\n"
                                       "sources:\n"
                                       "  - name: dosimeter\n"
                                       "    device: safecast_bgeigie\n"
                                    << "    serial: {device_path: " << (dir / "dosimeter").string()
                                    << ", baud_rate: 9600}\n"
                                       "    expected_rate_hz: 0.2\n"
                                       "    critical: false\n"
                                       "realtime: {enabled: false}\n";
  std::ofstream(dir / "source.yaml") << "description: \"a robot 1 m from a source\"\n"
                                        "profile: robot.yaml\n"
                                        "duration_s: 71\n"
                                        "materials: [{name: concrete, reflectivity: 0.25}]\n"
                                        "world:\n"
                                        "  boxes: [{center_m: [0, 0, -0.05], size_m: [10, 10, 0.1], material: concrete}]\n"
                                        "robot:\n"
                                        "  start_m: [0, 0]\n"
                                        "  base_height_m: 0.1\n"
                                        "  path: [{wait_s: 100}]\n"
                                        "sensors:\n"
                                        "  dosimeter:\n"
                                        "    sources: [{position_m: [1.0, 0.0, 0.1], dose_rate_usv_h_at_1m: 50}]\n"
                                        "    background_usv_h: 0.1\n";
  const Scenario scenario = load_scenario(dir / "source.yaml");
  Simulation sim(scenario, SimulationOptions{});
  const fs::path recording = dir / "dose.mcap";
  (void)sim.record(recording);

  const std::string command = kCairnd.string() + " --config " + (dir / "robot.yaml").string() + " --replay " +
                              recording.string() + " --lockstep --no-map --output-dir " + (dir / "out").string() +
                              " > " + (dir / "cairnd.log").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_text(dir / "cairnd.log");
  const nlohmann::json summary = nlohmann::json::parse(read_text(dir / "out/summary.json"));
  ASSERT_TRUE(summary.contains("dosimeter")) << summary.dump(2);
  const nlohmann::json& d = summary["dosimeter"]["decode.dosimeter"];
  EXPECT_EQ(d["readings"].get<int>(), 14) << d.dump(2);  // t = 5, 10, ..., 70 s
  EXPECT_EQ(d["valid_readings"].get<int>(), 3) << d.dump(2);  // 60, 65, 70 s
  EXPECT_EQ(d["decode_errors"].get<int>(), 0) << d.dump(2);
  // 50.1 µSv/h x 334 CPM per µSv/h = 16733 CPM: Poisson 1 sigma 0.8 %.
  EXPECT_NEAR(d["last_dose_rate_usv_h"].get<double>(), 50.1, 50.1 * 0.03) << d.dump(2);
  EXPECT_GE(d["max_dose_rate_usv_h"].get<double>(), d["last_dose_rate_usv_h"].get<double>());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn::sim
