// The simulated MTi-100 byte stream parses with cairn's Xbus parser and MTData2 decoder at the
// configured rate, with the device clock and a static robot's specific force and rate of turn.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "cairn/sim/trajectory.h"
#include "cairn/sim/xsens_simulator.h"

namespace cairn::sim {
namespace {

struct Collect final : drivers::XbusFrameSink {
  std::vector<drivers::XsensMtData2> messages;
  std::size_t unclean = 0;
  void on_frame(const drivers::XbusFrame& frame) override {
    if (frame.mid != drivers::xbus_mid::kMtData2) return;
    drivers::XsensMtData2 m;
    if (!drivers::decode_xsens_mtdata2(frame.payload, m).clean()) ++unclean;
    messages.push_back(m);
  }
};

Collect run(double rate_hz, double duration_s, std::vector<Time>* receive_times = nullptr) {
  World world;
  world.commit();
  RobotOptions robot;
  const Trajectory trajectory(world, robot, duration_s, 3);
  ImuOptions options;
  options.enabled = true;
  options.rate_hz = rate_hz;
  XsensSimulator sim(options, trajectory, Rigid3d::identity(), 0, 921600, Time::from_seconds(10.0), duration_s, 3);
  drivers::XbusFrameParser parser;
  Collect sink;
  const EmitFn emit = [&](Time t, std::uint16_t, std::span<const std::byte> bytes) {
    if (receive_times) receive_times->push_back(t);
    parser.feed(bytes, sink);
  };
  while (sim.next_time() != Time::max()) sim.emit_next(emit);
  EXPECT_EQ(parser.counters().total_rejected(), 0U);
  return sink;
}

TEST(XsensSimulator, StreamsMtData2AtTheConfiguredRateWithTheDeviceClock) {
  for (const double rate : {100.0, 200.0, 400.0}) {
    std::vector<Time> times;
    const Collect c = run(rate, 1.0, &times);
    ASSERT_EQ(c.messages.size(), static_cast<std::size_t>(rate)) << rate << " Hz";
    EXPECT_EQ(c.unclean, 0U);
    const auto ticks = static_cast<std::uint32_t>(10000.0 / rate);
    for (std::size_t i = 0; i < c.messages.size(); ++i) {
      const auto& m = c.messages[i];
      ASSERT_TRUE(m.packet_counter && m.sample_time_fine && m.acceleration && m.rate_of_turn && m.quaternion);
      EXPECT_EQ(*m.packet_counter, static_cast<std::uint16_t>(i));
      EXPECT_EQ(*m.sample_time_fine, XsensSimulator::kFirstSampleTimeFine + i * ticks);
      if (i > 0) {
        EXPECT_EQ((times[i] - times[i - 1]).ns(), static_cast<std::int64_t>(ticks) * 100000);
      }
    }
  }
}

TEST(XsensSimulator, StaticRobotMeasuresGravityAndNoRotationWithinTheNoise) {
  const Collect c = run(400.0, 1.0);
  ASSERT_FALSE(c.messages.empty());
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero();
  double acc_var = 0.0;
  for (const auto& m : c.messages) {
    const auto sample = drivers::to_imu_sample(m, Time());
    ASSERT_TRUE(sample.has_value());
    acc_mean += sample->linear_acceleration_m_s2;
    gyro_mean += sample->angular_velocity_rad_s;
    acc_var += (sample->linear_acceleration_m_s2 - Eigen::Vector3d(0, 0, 9.80665)).squaredNorm();
  }
  const double n = static_cast<double>(c.messages.size());
  acc_mean /= n;
  gyro_mean /= n;
  EXPECT_NEAR(acc_mean.z(), 9.80665, 0.005);
  EXPECT_NEAR(acc_mean.x(), 0.0, 0.005);
  // 10 °/h bias stability: ~5e-5 rad/s; the mean of 400 samples of 0.2 °/s (3.5e-3 rad/s) noise has
  // sigma 1.75e-4 rad/s per axis: 5 sigma plus the bias.
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(gyro_mean[i]), 1e-3) << "axis " << i;
  // Accelerometer white noise: 60 µg/√Hz × √400 Hz ≈ 0.0118 m/s² per axis.
  const double sigma = std::sqrt(acc_var / (3.0 * n));
  EXPECT_GT(sigma, 0.008);
  EXPECT_LT(sigma, 0.016);
}

}  // namespace
}  // namespace cairn::sim
