#include "cairn/sim/imu_kinematics.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace cairn::sim {
namespace {

constexpr double kGravity = 9.80665;

// Like the simulator's trajectory: poses on a 1 ms grid, linear in between. The body climbs a step:
// its vertical speed jumps from 0 to 4 m/s at 0.1003 s (between two 400 Hz samples) and decays with
// 40 ms, as a first-order filtered step does; meanwhile it pitches at 2 rad/s.
Rigid3d knot(int k) {
  const double t = k * 1e-3;
  const double tau = 0.04;
  const double onset = 0.1003;
  const double z = t < onset ? 0.0 : 0.16 * (1.0 - std::exp(-(t - onset) / tau));
  return Rigid3d(Eigen::Vector3d(0.3 * t, 0.0, z),
                 Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * t, Eigen::Vector3d::UnitY())));
}

Rigid3d body(double t) {
  const int k = static_cast<int>(std::floor(t * 1e3));
  const double a = t * 1e3 - k;
  const Rigid3d p = knot(k);
  const Rigid3d q = knot(k + 1);
  return Rigid3d((1 - a) * p.translation() + a * q.translation(), p.rotation().slerp(a, q.rotation()));
}

Eigen::Vector3d world_velocity(double t) {
  return (body(t + 1e-4).translation() - body(t - 1e-4).translation()) / 2e-4;
}

TEST(ImuKinematics, SamplesSumToTheExactChangeOfVelocityAcrossAnAbruptStep) {
  const double interval = 1.0 / 400.0;
  const double first = 0.05;
  const int samples = 28;  // 0.05 s to 0.12 s: ends while still climbing fast
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();
  Eigen::Vector3d dv_point = Eigen::Vector3d::Zero();
  for (int i = 0; i < samples; ++i) {
    const double t = first + i * interval;
    const ImuKinematics k = mean_imu_kinematics(body, t, interval, kGravity);
    const Eigen::Quaterniond R = body(t).rotation();
    dv += (R * k.specific_force_m_s2 - Eigen::Vector3d(0, 0, kGravity)) * interval;
    // What a point second difference over +-2 ms would have measured.
    const double h = 0.002;
    const Eigen::Vector3d a_point =
        (body(t + h).translation() - 2.0 * body(t).translation() + body(t - h).translation()) / (h * h);
    dv_point += a_point * interval;
  }
  const Eigen::Vector3d truth = world_velocity(first + (samples - 0.5) * interval) - world_velocity(first - 0.5 * interval);
  EXPECT_GT(truth.z(), 2.0);  // 4 m/s at the onset, decaying over 20 ms
  EXPECT_LT((dv - truth).norm(), 1e-6);
  // The point sample sees the jump in only one or two samples and gets it wrong by centimetres per second.
  EXPECT_GT((dv_point - truth).norm(), 0.05);
}

TEST(ImuKinematics, MeasuresAConstantPitchRateAndGravityInTheImuAxes) {
  const double t = 0.05;  // before the step: level drive at 0.3 m/s, pitching at 2 rad/s
  const ImuKinematics k = mean_imu_kinematics(body, t, 1.0 / 400.0, kGravity);
  EXPECT_NEAR(k.angular_velocity_rad_s.y(), 2.0, 1e-6);
  EXPECT_NEAR(k.angular_velocity_rad_s.x(), 0.0, 1e-9);
  const Eigen::Vector3d expected = body(t).rotation().conjugate() * Eigen::Vector3d(0, 0, kGravity);
  EXPECT_LT((k.specific_force_m_s2 - expected).norm(), 1e-6);
}

}  // namespace
}  // namespace cairn::sim
