#include "cairn/estimation/imu_preintegration.h"

#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/estimation/so3.h"
#include "synthetic_motion.h"

namespace cairn::estimation {
namespace {

using testing::SyntheticTrajectory;

struct DeltaError {
  double rotation_rad;
  double velocity_m_s;
  double position_m;
};

// Preintegrates exact IMU readings over [t0, t1] at `rate_hz` and compares with the true increments.
DeltaError preintegration_error(const SyntheticTrajectory& truth, double t0, double t1, double rate_hz) {
  const double dt = 1.0 / rate_hz;
  ImuPreintegration pre(ImuNoiseOptions{}, ImuBias{}, Time::from_seconds(t0), truth.gyro(t0), truth.accel(t0));
  const int steps = static_cast<int>((t1 - t0) * rate_hz + 0.5);
  for (int k = 1; k <= steps; ++k) {
    const double t = t0 + k * dt;
    EXPECT_TRUE(pre.integrate(Time::from_seconds(t), truth.gyro(t), truth.accel(t)).ok());
  }
  const testing::TrueState& si = truth.state(t0);
  const testing::TrueState& sj = truth.state(t1);
  const double span = t1 - t0;
  const Eigen::Vector3d& g = truth.gravity();
  const Eigen::Quaterniond dr_true = si.rotation.conjugate() * sj.rotation;
  const Eigen::Vector3d dv_true = si.rotation.conjugate() * (sj.velocity - si.velocity - g * span);
  const Eigen::Vector3d dp_true =
      si.rotation.conjugate() * (sj.position - si.position - si.velocity * span - 0.5 * g * span * span);
  return {so3::log_quaternion(Eigen::Quaterniond(pre.delta_rotation().conjugate() * dr_true)).norm(),
          (pre.delta_velocity_m_s() - dv_true).norm(), (pre.delta_position_m() - dp_true).norm()};
}

TEST(So3, ExpAndLogAreInverseIncludingNearIdentityAndNearPi) {
  for (const Eigen::Vector3d& phi : std::vector<Eigen::Vector3d>{Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Vector3d(1e-9, 2e-9, -1e-9),
                                    Eigen::Vector3d(0.0, 0.0, 3.1), Eigen::Vector3d(0.0, 0.0, 0.0)}) {
    EXPECT_LT((so3::log_quaternion(so3::exp_quaternion(phi)) - phi).norm(), 1e-12);
    EXPECT_LT((so3::log_matrix(so3::exp_matrix(phi)) - phi).norm(), 1e-9);
  }
}

TEST(So3, RightJacobianMatchesNumericDifference) {
  const Eigen::Vector3d phi(0.4, -0.7, 0.2);
  const double eps = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * eps;
    // Exp(phi + d) = Exp(phi) Exp(Jr d).
    const Eigen::Vector3d numeric =
        so3::log_matrix(so3::exp_matrix(phi).transpose() * so3::exp_matrix(phi + d)) / eps;
    EXPECT_LT((numeric - so3::right_jacobian(phi).col(k)).norm(), 1e-5);
  }
  EXPECT_LT((so3::right_jacobian(phi) * so3::right_jacobian_inverse(phi) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(ImuPreintegration, MatchesNumericallyIntegratedSinusoidalMotion) {
  const SyntheticTrajectory truth(testing::sinusoidal_motion(), 2.0);
  const DeltaError e = preintegration_error(truth, 0.3, 0.8, 200.0);
  std::printf("200 Hz over 0.5 s: rotation %.2e rad, velocity %.2e m/s, position %.2e m\n", e.rotation_rad,
              e.velocity_m_s, e.position_m);
  // Reference numbers: increments over 0.5 s are about 0.4 rad, 5 m/s and 1.2 m.
  EXPECT_LT(e.rotation_rad, 2e-5);
  EXPECT_LT(e.velocity_m_s, 2e-4);
  EXPECT_LT(e.position_m, 5e-5);
}

TEST(ImuPreintegration, MidpointErrorShrinksQuadraticallyWithRate) {
  const SyntheticTrajectory truth(testing::sinusoidal_motion(), 2.0);
  const DeltaError coarse = preintegration_error(truth, 0.2, 1.2, 100.0);
  const DeltaError fine = preintegration_error(truth, 0.2, 1.2, 200.0);
  // Second order: halving dt divides the error by ~4 (allow 3).
  EXPECT_GT(coarse.rotation_rad / fine.rotation_rad, 3.0);
  EXPECT_GT(coarse.velocity_m_s / fine.velocity_m_s, 3.0);
  EXPECT_GT(coarse.position_m / fine.position_m, 3.0);
}

ImuPreintegration integrate_at(const SyntheticTrajectory& truth, const ImuBias& bias, double t0, double t1) {
  ImuPreintegration pre(ImuNoiseOptions{}, bias, Time::from_seconds(t0), truth.gyro(t0), truth.accel(t0));
  for (double t = t0 + 0.005; t <= t1 + 1e-9; t += 0.005) {
    EXPECT_TRUE(pre.integrate(Time::from_seconds(t), truth.gyro(t), truth.accel(t)).ok());
  }
  return pre;
}

TEST(ImuPreintegration, BiasJacobiansMatchNumericReintegration) {
  const SyntheticTrajectory truth(testing::sinusoidal_motion(), 2.0);
  ImuBias bias;
  bias.gyro_rad_s = Eigen::Vector3d(0.01, -0.02, 0.005);
  bias.accel_m_s2 = Eigen::Vector3d(0.1, 0.05, -0.2);
  const ImuPreintegration pre = integrate_at(truth, bias, 0.1, 0.6);
  const double eps = 1e-6;
  for (int k = 0; k < 6; ++k) {
    ImuBias plus = bias;
    ImuBias minus = bias;
    if (k < 3) {
      plus.gyro_rad_s[k] += eps;
      minus.gyro_rad_s[k] -= eps;
    } else {
      plus.accel_m_s2[k - 3] += eps;
      minus.accel_m_s2[k - 3] -= eps;
    }
    const ImuPreintegration p = integrate_at(truth, plus, 0.1, 0.6);
    const ImuPreintegration m = integrate_at(truth, minus, 0.1, 0.6);
    const Eigen::Vector3d d_rot =
        (so3::log_quaternion(Eigen::Quaterniond(pre.delta_rotation().conjugate() * p.delta_rotation())) -
         so3::log_quaternion(Eigen::Quaterniond(pre.delta_rotation().conjugate() * m.delta_rotation()))) /
        (2 * eps);
    const Eigen::Vector3d d_vel = (p.delta_velocity_m_s() - m.delta_velocity_m_s()) / (2 * eps);
    const Eigen::Vector3d d_pos = (p.delta_position_m() - m.delta_position_m()) / (2 * eps);
    if (k < 3) {
      EXPECT_LT((d_rot - pre.d_rotation_d_gyro_bias().col(k)).norm(), 1e-6) << "gyro axis " << k;
      EXPECT_LT((d_vel - pre.d_velocity_d_gyro_bias().col(k)).norm(), 1e-6) << "gyro axis " << k;
      EXPECT_LT((d_pos - pre.d_position_d_gyro_bias().col(k)).norm(), 1e-6) << "gyro axis " << k;
    } else {
      EXPECT_LT(d_rot.norm(), 1e-9);
      EXPECT_LT((d_vel - pre.d_velocity_d_accel_bias().col(k - 3)).norm(), 1e-6) << "accel axis " << k - 3;
      EXPECT_LT((d_pos - pre.d_position_d_accel_bias().col(k - 3)).norm(), 1e-6) << "accel axis " << k - 3;
    }
  }
}

TEST(ImuPreintegration, FirstOrderBiasCorrectionApproachesReintegration) {
  const SyntheticTrajectory truth(testing::sinusoidal_motion(), 2.0);
  const ImuPreintegration pre = integrate_at(truth, ImuBias{}, 0.1, 0.6);
  ImuBias changed;
  changed.gyro_rad_s = Eigen::Vector3d(0.01, -0.01, 0.02);
  changed.accel_m_s2 = Eigen::Vector3d(-0.1, 0.2, 0.05);
  const ImuPreintegration exact = integrate_at(truth, changed, 0.1, 0.6);
  const PreintegratedDelta corrected = pre.corrected(changed);
  const double change = (exact.delta_position_m() - pre.delta_position_m()).norm();
  EXPECT_GT(change, 1e-3);
  EXPECT_LT((corrected.position_m - exact.delta_position_m()).norm(), 0.02 * change);
  EXPECT_LT((corrected.velocity_m_s - exact.delta_velocity_m_s()).norm(),
            0.02 * (exact.delta_velocity_m_s() - pre.delta_velocity_m_s()).norm());
  EXPECT_LT(so3::log_quaternion(Eigen::Quaterniond(corrected.rotation.conjugate() * exact.delta_rotation())).norm(),
            1e-5);
  ImuPreintegration reintegrated = pre;
  reintegrated.reintegrate(changed);
  EXPECT_LT((reintegrated.delta_position_m() - exact.delta_position_m()).norm(), 1e-12);
}

TEST(ImuPreintegration, CovarianceMatchesMonteCarloSpread) {
  ImuNoiseOptions noise;
  noise.gyro_noise_density_rad_s_sqrt_hz = 0.01;
  noise.accel_noise_density_m_s2_sqrt_hz = 0.1;
  const double rate_hz = 200.0;
  const double dt = 1.0 / rate_hz;
  const int steps = 60;
  const Eigen::Vector3d gyro(0.3, -0.2, 0.5);
  const Eigen::Vector3d accel(0.5, 0.2, 9.8);
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sg = noise.gyro_noise_density_rad_s_sqrt_hz / std::sqrt(dt);
  const double sa = noise.accel_noise_density_m_s2_sqrt_hz / std::sqrt(dt);
  auto noisy = [&](const Eigen::Vector3d& v, double s) {
    return Eigen::Vector3d(v + s * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
  };
  const ImuPreintegration nominal = [&] {
    ImuPreintegration p(noise, ImuBias{}, Time(), gyro, accel);
    for (int k = 1; k <= steps; ++k) {
      EXPECT_TRUE(p.integrate(Time::from_seconds(k * dt), gyro, accel).ok());
    }
    return p;
  }();
  const int runs = 250;
  Eigen::Matrix<double, 9, 9> sample_cov = Eigen::Matrix<double, 9, 9>::Zero();
  for (int r = 0; r < runs; ++r) {
    // Noise per interval: the midpoint of independent samples halves the variance, so feed the same
    // noisy value at both ends of an interval by holding each sample (matches the discrete model).
    ImuPreintegration p(noise, ImuBias{}, Time(), gyro, accel);
    Eigen::Vector3d g_held = noisy(gyro, sg);
    Eigen::Vector3d a_held = noisy(accel, sa);
    for (int k = 1; k <= steps; ++k) {
      // Two samples 1 ns apart carry each interval's noisy value at both of its ends.
      EXPECT_TRUE(p.integrate(Time::from_ns(static_cast<std::int64_t>(k * dt * 1e9) - 1), g_held, a_held).ok());
      g_held = noisy(gyro, sg);
      a_held = noisy(accel, sa);
      EXPECT_TRUE(p.integrate(Time::from_ns(static_cast<std::int64_t>(k * dt * 1e9)), g_held, a_held).ok());
    }
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(0) = so3::log_quaternion(Eigen::Quaterniond(nominal.delta_rotation().conjugate() * p.delta_rotation()));
    e.segment<3>(3) = p.delta_velocity_m_s() - nominal.delta_velocity_m_s();
    e.segment<3>(6) = p.delta_position_m() - nominal.delta_position_m();
    sample_cov += e * e.transpose() / runs;
  }
  for (int i = 0; i < 9; ++i) {
    const double predicted = nominal.covariance()(i, i);
    EXPECT_NEAR(sample_cov(i, i) / predicted, 1.0, 0.35) << "diagonal entry " << i;
  }
  EXPECT_LT((nominal.covariance() - nominal.covariance().transpose()).norm(), 1e-15);
}

TEST(ImuPreintegration, RejectsSampleNotAfterPreviousAndNonFinite) {
  ImuPreintegration pre(ImuNoiseOptions{}, ImuBias{}, Time::from_ns(1000), Eigen::Vector3d::Zero(),
                        Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(pre.integrate(Time::from_ns(1000), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).ok());
  EXPECT_FALSE(pre.integrate(Time::from_ns(2000), Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::UnitZ()).ok());
  EXPECT_EQ(pre.sample_count(), 1U);
  EXPECT_TRUE(pre.integrate(Time::from_ns(2000), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()).ok());
  EXPECT_EQ(pre.sample_count(), 2U);
}

}  // namespace
}  // namespace cairn::estimation
