// The simulated bGeigie: lines every 5 s that cairn's parser reads, counts that follow the inverse
// square, attenuation through a wall, the device's 60 s CPM window, and repeatable with a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"
#include "cairn/sim/dosimeter_simulator.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {
namespace {

struct Lines {
  std::vector<Time> received;
  std::vector<drivers::BgeigieReading> readings;
  std::vector<std::string> raw;
};

// The robot stands at `at` for `duration_s`; the world holds a floor far below and `wall` if set.
Lines run(const DosimeterOptions& options, const Eigen::Vector2d& at, double duration_s, bool wall,
          std::uint64_t seed = 1) {
  World world;
  world.add_mesh(make_box_mesh({200.0, 200.0, 0.1}), world.add_material({}));  // floor, top at z = 0.05
  if (wall) {
    TriangleMesh w = make_box_mesh({0.3, 10.0, 4.0});  // 0.3 m thick, between the robot and the source
    w.transform(Rigid3d::from_translation_rpy({2.0, 0.0, 2.0}, 0.0, 0.0, 0.0));
    world.add_mesh(w, 0);
  }
  world.commit();
  RobotOptions robot;
  robot.start_m = at;
  robot.path.push_back(PathStep{std::nullopt, 0.3, duration_s + 1.0});
  const Trajectory trajectory(world, robot, duration_s, seed);
  DosimeterSimulator sim(options, world, trajectory, Rigid3d::from_translation_rpy({0.0, 0.0, 0.4}, 0.0, 0.0, 0.0), 7, 9600,
                         Time::from_seconds(1000.0), duration_s, seed);
  Lines out;
  const EmitFn emit = [&](Time t, std::uint16_t stream, std::span<const std::byte> bytes) {
    EXPECT_EQ(stream, 7);
    std::string line(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
    line.resize(line.size() - 2);
    const Result<drivers::BgeigieLine> parsed = drivers::parse_bgeigie_line(line, out.raw.size() + 1);
    ASSERT_TRUE(parsed) << parsed.error().message;
    out.received.push_back(t);
    out.readings.push_back(parsed->reading);
    out.raw.push_back(line);
  };
  while (sim.next_time() != Time::max()) sim.emit_next(emit);
  return out;
}

DosimeterOptions source_at_origin(double usv_h_at_1m) {
  DosimeterOptions o;
  o.enabled = true;
  o.sources.push_back({Eigen::Vector3d(0.0, 0.0, 0.55), usv_h_at_1m});
  o.background_usv_h = 0.1;
  return o;
}

double mean_cpm(const Lines& lines) {
  double sum = 0.0;
  for (const auto& r : lines.readings) sum += static_cast<double>(r.counts_in_5_s) * 12.0;
  return sum / static_cast<double>(lines.readings.size());
}

TEST(DosimeterSimulator, LinesEveryFiveSecondsWithTheDevicesCpmWindow) {
  const Lines lines = run(source_at_origin(50.0), {3.0, 0.0}, 120.0, false);
  ASSERT_EQ(lines.readings.size(), 23U);  // 5, 10, ... 115 s (the 120 s line is past the end)
  for (std::size_t i = 0; i < lines.readings.size(); ++i) {
    const drivers::BgeigieReading& r = lines.readings[i];
    EXPECT_EQ(r.model, 'N');
    EXPECT_EQ(r.time, Time::from_seconds(1000.0 + 5.0 * static_cast<double>(i + 1)));
    // Received after the line's UART time at 9600 baud (~94 ms).
    EXPECT_NEAR((lines.received[i] - r.time).to_seconds(), 0.094, 0.001);
    EXPECT_EQ(r.counts_valid, i >= 11) << i;
    std::uint32_t window = 0;
    for (std::size_t k = i >= 11 ? i - 11 : 0; k <= i; ++k) window += lines.readings[k].counts_in_5_s;
    EXPECT_EQ(r.counts_per_minute, window) << i;
    if (i > 0) {
      EXPECT_EQ(r.total_counts, lines.readings[i - 1].total_counts + r.counts_in_5_s);
    }
    EXPECT_FALSE(r.position.valid);
  }
}

TEST(DosimeterSimulator, CountsFollowTheInverseSquareAndAWallAttenuates) {
  const DosimeterOptions o = source_at_origin(50.0);
  // Dosimeter 3 m from the source (same height): 50 / 9 + 0.1 = 5.66 µSv/h, 1889 CPM.
  const double expected_cpm = (50.0 / 9.0 + 0.1) * 334.0;
  const Lines near = run(o, {3.0, 0.0}, 300.0, false);
  EXPECT_NEAR(mean_cpm(near), expected_cpm, 4.0 * std::sqrt(expected_cpm / 12.0) * 12.0 / std::sqrt(59.0));
  const Lines far = run(o, {6.0, 0.0}, 300.0, false);
  EXPECT_NEAR(mean_cpm(near) / mean_cpm(far), (50.0 / 9.0 + 0.1) / (50.0 / 36.0 + 0.1), 0.25);
  // 0.3 m of solid at 15 / m: exp(-4.5) = 1.1 %.
  const Lines behind_wall = run(o, {3.0, 0.0}, 300.0, true);
  EXPECT_NEAR(mean_cpm(behind_wall), (50.0 / 9.0 * std::exp(-4.5) + 0.1) * 334.0, 25.0);
  World world;
  TriangleMesh w = make_box_mesh({0.3, 10.0, 4.0});
  w.transform(Rigid3d::from_translation_rpy({2.0, 0.0, 2.0}, 0.0, 0.0, 0.0));
  world.add_mesh(w, world.add_material({}));
  world.commit();
  EXPECT_NEAR(solid_path_m(world, {3.0, 0.0, 1.0}, {0.0, 0.0, 1.0}), 0.3, 1e-4);
  EXPECT_NEAR(solid_path_m(world, {3.0, 0.0, 1.0}, {2.0, 0.0, 1.0}), 0.15, 1e-4);  // ends inside
  EXPECT_EQ(solid_path_m(world, {3.0, 0.0, 1.0}, {2.5, 0.0, 1.0}), 0.0);
}

TEST(DosimeterSimulator, ASeedRepeatsTheRunAndAnotherChangesTheCounts) {
  const DosimeterOptions o = source_at_origin(5.0);
  const Lines a = run(o, {2.0, 0.0}, 60.0, false, 3);
  const Lines b = run(o, {2.0, 0.0}, 60.0, false, 3);
  const Lines c = run(o, {2.0, 0.0}, 60.0, false, 4);
  EXPECT_EQ(a.raw, b.raw);
  EXPECT_NE(a.raw, c.raw);
}

}  // namespace
}  // namespace cairn::sim
