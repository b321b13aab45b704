#include "cairn/daemon/sweep_odometry.h"

#include <cmath>
#include <optional>

#include <gtest/gtest.h>

namespace cairn::daemon {
namespace {

constexpr double kImuRateHz = 400.0;
constexpr double kSpeedMS = 0.5;
constexpr double kStopS = 1.5;  // the robot drives straight until here, then stands

// Level ground, straight ahead: the IMU reads gravity only (the stop is a step, as at a waypoint).
void feed(SweepOdometry& odometry, double from_s, double to_s) {
  for (int i = static_cast<int>(std::lround(from_s * kImuRateHz)); i <= std::lround(to_s * kImuRateHz); ++i) {
    const double t = i / kImuRateHz;
    if (i % 4 == 0) {
      const double v = t < kStopS ? kSpeedMS : 0.0;
      TrackEncoderSample e;
      e.receive_time = Time::from_seconds(t);
      e.left_velocity_m_s = v;
      e.right_velocity_m_s = v;
      ASSERT_TRUE(odometry.add_track_encoders(e));
    }
    ImuSample s;
    s.receive_time = Time::from_seconds(t);
    s.angular_velocity_rad_s = Eigen::Vector3d::Zero();
    s.linear_acceleration_m_s2 = Eigen::Vector3d(0.0, 0.0, 9.80665);
    // The stop: one sample of the deceleration.
    if (std::abs(t - kStopS) < 0.5 / kImuRateHz) s.linear_acceleration_m_s2.x() = -kSpeedMS * kImuRateHz;
    ASSERT_TRUE(odometry.add_imu(s));
  }
}

// A sweep of points on a ring of walls 5 m away, spread over [start, end].
PointCloud ring_sweep(Time start, Time end) {
  PointCloud cloud;
  cloud.frame_time = start;
  cloud.frame_id = "base_link";
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * 7.0 * i / n;
    const std::int64_t offset = (end - start).ns() * i / (n - 1);
    cloud.push_back(Eigen::Vector3f(5.0F * static_cast<float>(std::cos(a)), 5.0F * static_cast<float>(std::sin(a)),
                                    0.5F * static_cast<float>(std::sin(3.0 * a))),
                    offset, 1.0F, static_cast<std::uint16_t>(i % 16));
  }
  return cloud;
}

TEST(SweepOdometry, AForcedSweepEndingAfterTheNewestImuSampleKeepsTheOdometrysStop) {
  // The recording ends (or the IMU stalls) 0.1 s before the sweep does: the sweep is registered forced,
  // its end past the newest wheel-inertial pose. The robot stopped at 1.5 s; the end pose must stay
  // where the odometry stopped, not be carried on at the lidar trajectory's last speed.
  SweepOdometryOptions options;
  options.wio.threaded_solver = false;
  SweepOdometry odometry(options);
  feed(odometry, 0.0, 2.4);
  ASSERT_TRUE(odometry.latest().has_value());
  const Time sweep_start = Time::from_seconds(1.0);
  const Time sweep_end = Time::from_seconds(2.5);
  odometry.queue_sweep(ring_sweep(sweep_start, sweep_end), Rigid3d(), Eigen::Vector3d::Zero());
  EXPECT_EQ(odometry.register_ready(false, [](const RegisteredSweep&) {}), 0u);  // the IMU does not cover it
  std::optional<Rigid3d> end_pose;
  EXPECT_EQ(odometry.register_ready(true, [&](const RegisteredSweep& r) { end_pose = r.result.T_local_base; }), 1u);
  ASSERT_TRUE(end_pose.has_value());
  EXPECT_EQ(odometry.stats().sweeps_forced, 1u);
  const std::optional<Rigid3d> start_pose = odometry.lidar_pose_at(sweep_start);
  ASSERT_TRUE(start_pose.has_value());
  // Truth: 0.25 m from 1.0 s to the stop, then nothing.
  const double travelled_m = end_pose->translation().x() - start_pose->translation().x();
  EXPECT_NEAR(travelled_m, kSpeedMS * (kStopS - 1.0), 0.03);
}

TEST(SweepOdometry, SweepsBeforeTheOdometrysFirstPoseAreCountedAndLeftOut) {
  // The lidar streams from 0 s; the wheel-inertial odometry needs 0.5 s of quiet IMU first. A sweep
  // that ends before its first pose is dropped and counted; the next one starts the trajectory.
  SweepOdometryOptions options;
  options.wio.threaded_solver = false;
  SweepOdometry odometry(options);
  odometry.queue_sweep(ring_sweep(Time::from_seconds(0.0), Time::from_seconds(0.3)), Rigid3d(), Eigen::Vector3d::Zero());
  odometry.queue_sweep(ring_sweep(Time::from_seconds(0.3), Time::from_seconds(0.9)), Rigid3d(), Eigen::Vector3d::Zero());
  feed(odometry, 0.0, 1.0);
  int registered = 0;
  EXPECT_EQ(odometry.register_ready(false, [&](const RegisteredSweep&) { ++registered; }), 2u);
  EXPECT_EQ(registered, 1);
  EXPECT_EQ(odometry.stats().sweeps_before_odometry, 1u);
  EXPECT_EQ(odometry.stats().sweeps_rejected, 0u);
  EXPECT_TRUE(odometry.lidar_inertial().started());
  EXPECT_FALSE(odometry.lidar_pose_at(Time::from_seconds(0.35)).has_value());
  EXPECT_TRUE(odometry.lidar_pose_at(Time::from_seconds(0.8)).has_value());
}

}  // namespace
}  // namespace cairn::daemon
