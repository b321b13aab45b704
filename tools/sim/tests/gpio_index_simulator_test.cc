// The simulated actuator index pulse (gpio_index_pulse angle source, config/profiles/sim-index.yaml):
// one GPIO edge record per actuator turn at θ = 0 of the simulated mount, within the configured edge
// jitter, on the index source's line and edge; the actuator speed variation bends θ(t) and leaves a
// scenario without it unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "cairn/core/mcap_reader.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"

namespace cairn::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = CAIRN_SOURCE_DIR;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("cairn_sim_gpio_test_" + std::to_string(::getpid()) + "_" + name);
}

struct Recorded {
  std::map<std::string, std::vector<std::pair<Time, std::vector<std::byte>>>> by_topic;
};

Recorded record(const Scenario& scenario, const fs::path& profile, double duration_s, const std::string& name) {
  SimulationOptions options;
  options.duration_s = duration_s;
  options.profile = profile;
  Simulation sim(scenario, options);
  const fs::path out = temp_file(name);
  sim.record(out);
  Recorded r;
  McapReader reader(out);
  std::map<std::uint16_t, std::string> topics;
  for (const McapChannel& c : reader.channels()) topics[c.id] = c.topic;
  const McapReadResult result = reader.read_messages([&](const McapMessageView& m) {
    r.by_topic[topics[m.channel_id]].emplace_back(m.log_time, std::vector<std::byte>(m.data.begin(), m.data.end()));
    return true;
  });
  EXPECT_TRUE(result.complete) << result.error;
  fs::remove(out);
  return r;
}

daemon::SourceOptions spinning_source() {
  daemon::SourceOptions s;
  daemon::ActuatedMountOptions m;
  m.nominal_rate_hz = 0.5;
  s.actuated_mount = m;
  return s;
}

TEST(MountModel, SpeedVariationBendsTheAngleAndTimeAtAngleInvertsIt) {
  const MountModel uniform(spinning_source(), 30.0);
  const MountModel varied(spinning_source(), 30.0, {0.02, 4.0});
  for (double t = 0.0; t < 10.0; t += 0.37) {
    // No variation: the constant-speed formula, bit for bit.
    EXPECT_EQ(uniform.angle_rad(t), std::numbers::pi / 6.0 + kTwoPi * 0.5 * t);
    // ±2 % of 0.5 turn/s over 4 s: at most 2 · 0.5 · 0.02 · 4 rad = 0.08 rad ahead of the uniform angle.
    const double ahead = varied.angle_rad(t) - uniform.angle_rad(t);
    EXPECT_GE(ahead, 0.0);
    EXPECT_LE(ahead, 0.08 + 1e-12);
    EXPECT_NEAR(varied.time_at_angle(varied.angle_rad(t)), t, 1e-9);
  }
  EXPECT_NEAR(varied.angle_rad(2.0) - uniform.angle_rad(2.0), 0.08, 1e-12);  // half a variation period
  EXPECT_THROW(MountModel(spinning_source(), 0.0, {0.6, 4.0}), std::invalid_argument);
}

TEST(GpioIndexSimulator, OnePulsePerTurnAtThetaZeroWithinTheJitterOnTheProfilesLine) {
  Scenario scenario = load_scenario(kSource / "tools/sim/scenarios/ramps.yaml");
  scenario.vlp16.actuator_speed_variation = 0.02;
  scenario.vlp16.actuator_speed_variation_period_s = 3.0;
  scenario.vlp16.index_pulse_jitter_s = 50e-6;
  const double duration_s = 9.5;
  const Recorded r = record(scenario, kSource / "config/profiles/sim-index.yaml", duration_s, "index.mcap");
  const auto it = r.by_topic.find("/actuator_index/data");
  ASSERT_NE(it, r.by_topic.end());

  const daemon::RobotProfile profile = daemon::load_robot_profile(kSource / "config/profiles/sim-index.yaml");
  const daemon::SourceOptions& lidar = *profile.find_source("vlp16");
  const MountModel mount(lidar, 0.0, {0.02, 3.0});
  const Time start = Time::from_seconds(scenario.start_time_s);
  // θ(0) = 0 and θ(9.5 s) ≈ 4.75 turns: pulses at turns 0..4.
  ASSERT_EQ(it->second.size(), 5U);
  double sum_sq_s = 0.0;
  std::vector<double> intervals;
  Time previous;
  for (std::size_t k = 0; k < it->second.size(); ++k) {
    const auto& [log_time, bytes] = it->second[k];
    const auto record = drivers::decode_gpio_edge_record(bytes);
    ASSERT_TRUE(record.ok()) << record.error().message;
    EXPECT_EQ(record->edge.line, 17U);
    EXPECT_EQ(record->edge.direction, GpioEdge::Direction::kRising);
    EXPECT_EQ(record->flags, 0);
    EXPECT_EQ(record->edge.receive_time, log_time);
    const double latency_s = (record->edge.receive_time - record->edge.event_time).to_seconds();
    EXPECT_GE(latency_s, 50e-6);
    EXPECT_LE(latency_s, 100e-6);
    // The edge is at θ = 2πk of the simulated mount, within 4 σ = 200 µs (clamped).
    const double t_s = (record->edge.event_time - start).to_seconds();
    const double error_s = (mount.angle_rad(t_s) - kTwoPi * static_cast<double>(k)) / mount.rate_rad_s(t_s);
    EXPECT_LE(std::abs(error_s), 200e-6 + 1e-8) << "pulse " << k;
    sum_sq_s += error_s * error_s;
    if (k > 0) intervals.push_back((record->edge.event_time - previous).to_seconds());
    previous = record->edge.event_time;
  }
  // A jitter, of about the configured σ (5 samples: loose bounds).
  const double rms_s = std::sqrt(sum_sq_s / static_cast<double>(it->second.size()));
  EXPECT_GT(rms_s, 10e-6);
  EXPECT_LT(rms_s, 150e-6);
  // The speed variation shows in the turn periods (measured 1.985..2.014 s), far more than the jitter.
  const auto [shortest, longest] = std::minmax_element(intervals.begin(), intervals.end());
  std::printf("index pulses: rms edge error %.1f us, turn periods %.4f..%.4f s\n", rms_s * 1e6, *shortest, *longest);
  EXPECT_GT(*longest - *shortest, 0.01);  // constant speed: < 0.4 ms (jitter only)
  EXPECT_LT(*longest - *shortest, 0.2);
}

TEST(GpioIndexSimulator, ConstantSpeedProfilesGetNoIndexStreamAndTheLidarBytesDoNotChange) {
  const Scenario scenario = load_scenario(kSource / "tools/sim/scenarios/ramps.yaml");
  const Recorded plain = record(scenario, kSource / "config/profiles/sim.yaml", 2.5, "plain.mcap");
  const Recorded index = record(scenario, kSource / "config/profiles/sim-index.yaml", 2.5, "with_index.mcap");
  EXPECT_EQ(plain.by_topic.count("/actuator_index/data"), 0U);
  ASSERT_EQ(index.by_topic.at("/actuator_index/data").size(), 2U);  // t = 0 and 2 s
  for (const char* topic : {"/vlp16/data", "/imu/data", "/tracks/data"}) {
    EXPECT_TRUE(plain.by_topic.at(topic) == index.by_topic.at(topic)) << topic;
  }
}

}  // namespace
}  // namespace cairn::sim
