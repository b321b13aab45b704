// Simulated CANopen track encoder frames decode with cairn's TrackEncoderDecoder (canopen_tpdo preset)
// to the commanded track speeds, one sample per SYNC.
#include <gtest/gtest.h>

#include <vector>

#include "cairn/drivers/can/track_encoder_decoder.h"
#include "cairn/sim/track_encoder_simulator.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {
namespace {

TEST(TrackEncoderSimulator, FramesDecodeToTheCommandedTrackSpeedsAtTheSyncRate) {
  World world;
  world.commit();
  RobotOptions robot;
  robot.path.push_back(PathStep{Eigen::Vector2d(100.0, 0.0), 0.3, 0.0});
  const Trajectory trajectory(world, robot, 1.0, 5);
  TracksOptions options;
  options.enabled = true;
  options.gear_ratio = 30.0;
  TrackEncoderSimulator sim(options, trajectory, 0, Time::from_seconds(5.0), 1.0, 5);
  drivers::TrackEncoderDecoder decoder(drivers::make_canopen_tpdo_config(sim.preset()), Time::from_seconds(5.0));
  std::vector<TrackEncoderSample> samples;
  std::size_t frames = 0;
  const EmitFn emit = [&](Time t, std::uint16_t, std::span<const std::byte> wire) {
    ++frames;
    auto r = decoder.decode(wire, t);
    ASSERT_TRUE(r.ok());
    if (*r) samples.push_back(**r);
  };
  while (sim.next_time() != Time::max()) sim.emit_next(emit);
  EXPECT_EQ(samples.size(), 100U);  // 10 ms SYNC period
  EXPECT_EQ(decoder.stats().rejected_wire, 0U);
  EXPECT_EQ(decoder.stats().heartbeat_frames, 20U);
  ASSERT_FALSE(samples.empty());
  const TrackEncoderSample& last = samples.back();
  EXPECT_NEAR(last.left_velocity_m_s, 0.3, 0.01);
  EXPECT_NEAR(last.right_velocity_m_s, 0.3, 0.01);
  ASSERT_TRUE(last.left_ticks.has_value());
  // ~0.29 m travelled by the last SYNC at 0.99 s: ticks = travel / (2π·0.1 / (4096·30)).
  EXPECT_NEAR(static_cast<double>(*last.left_ticks) * 2.0 * M_PI * 0.1 / (4096.0 * 30.0), 0.3 * 0.99, 0.01);
}

}  // namespace
}  // namespace cairn::sim
