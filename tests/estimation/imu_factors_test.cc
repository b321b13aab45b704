#include "cairn/estimation/imu_factors.h"

#include <memory>
#include <random>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "cairn/estimation/so3.h"
#include "cairn/estimation/track_velocity_factor.h"
#include "synthetic_motion.h"

namespace cairn::estimation {
namespace {

using Blocks = std::vector<std::vector<double>>;

std::vector<double> residual(const ceres::CostFunction& cost, const Blocks& blocks) {
  std::vector<const double*> pointers;
  for (const auto& b : blocks) {
    pointers.push_back(b.data());
  }
  std::vector<double> r(static_cast<std::size_t>(cost.num_residuals()));
  EXPECT_TRUE(cost.Evaluate(pointers.data(), r.data(), nullptr));
  return r;
}

// Compares the cost's Jacobians with central differences in every ambient coordinate.
void expect_jacobians_match_numeric(const ceres::CostFunction& cost, const Blocks& blocks, double tolerance) {
  const int m = cost.num_residuals();
  std::vector<const double*> pointers;
  std::vector<std::vector<double>> jacobians;
  for (const auto& b : blocks) {
    pointers.push_back(b.data());
    jacobians.emplace_back(b.size() * static_cast<std::size_t>(m));
  }
  std::vector<double*> jacobian_pointers;
  for (auto& j : jacobians) {
    jacobian_pointers.push_back(j.data());
  }
  std::vector<double> r(static_cast<std::size_t>(m));
  ASSERT_TRUE(cost.Evaluate(pointers.data(), r.data(), jacobian_pointers.data()));
  const double eps = 1e-6;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    for (std::size_t c = 0; c < blocks[b].size(); ++c) {
      Blocks plus = blocks;
      Blocks minus = blocks;
      plus[b][c] += eps;
      minus[b][c] -= eps;
      const std::vector<double> rp = residual(cost, plus);
      const std::vector<double> rm = residual(cost, minus);
      for (int i = 0; i < m; ++i) {
        const double numeric = (rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)]) / (2 * eps);
        const double analytic = jacobians[b][static_cast<std::size_t>(i) * blocks[b].size() + c];
        EXPECT_NEAR(analytic, numeric, tolerance * std::max(1.0, std::abs(numeric)))
            << "block " << b << " coordinate " << c << " residual " << i;
      }
    }
  }
}

std::vector<double> quaternion_block(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }
std::vector<double> vector_block(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct Interval {
  ImuPreintegration pre;
  testing::TrueState si;
  testing::TrueState sj;
};

Interval make_interval(const ImuBias& true_bias, const ImuBias& linearisation_bias) {
  static const testing::SyntheticTrajectory truth(testing::sinusoidal_motion(), 2.0);
  const double t0 = 0.4;
  const double t1 = 0.5;
  ImuPreintegration pre(ImuNoiseOptions{}, linearisation_bias, Time::from_seconds(t0),
                        truth.gyro(t0) + true_bias.gyro_rad_s, truth.accel(t0) + true_bias.accel_m_s2);
  for (int k = 1; k <= 20; ++k) {
    const double t = t0 + k * 0.005;
    EXPECT_TRUE(pre.integrate(Time::from_seconds(t), truth.gyro(t) + true_bias.gyro_rad_s,
                              truth.accel(t) + true_bias.accel_m_s2)
                    .ok());
  }
  return {pre, truth.state(t0), truth.state(t1)};
}

Blocks imu_blocks(const testing::TrueState& si, const testing::TrueState& sj, const ImuBias& bias) {
  std::vector<double> b(6);
  for (int k = 0; k < 3; ++k) {
    b[static_cast<std::size_t>(k)] = bias.gyro_rad_s[k];
    b[static_cast<std::size_t>(k) + 3] = bias.accel_m_s2[k];
  }
  return {vector_block(si.position), quaternion_block(si.rotation), vector_block(si.velocity), b,
          vector_block(sj.position), quaternion_block(sj.rotation), vector_block(sj.velocity)};
}

double norm(const std::vector<double>& r) {
  double s = 0;
  for (double x : r) {
    s += x * x;
  }
  return std::sqrt(s);
}

TEST(ImuPreintegrationCost, VanishesAtTrueStatesAndGrowsWhenPerturbed) {
  ImuBias bias;
  bias.gyro_rad_s = Eigen::Vector3d(0.01, -0.02, 0.01);
  bias.accel_m_s2 = Eigen::Vector3d(0.1, -0.05, 0.08);
  // Linearised at zero bias: the cost must correct to the true bias at first order.
  const Interval in = make_interval(bias, ImuBias{});
  const std::unique_ptr<ceres::CostFunction> cost(make_imu_preintegration_cost(in.pre));
  const double at_truth = norm(residual(*cost, imu_blocks(in.si, in.sj, bias)));
  testing::TrueState moved = in.sj;
  moved.position += Eigen::Vector3d(0.01, 0.0, 0.0);
  const double perturbed = norm(residual(*cost, imu_blocks(in.si, moved, bias)));
  EXPECT_LT(at_truth, 0.5);  // whitened: below one sigma
  EXPECT_GT(perturbed, 100.0 * at_truth);
}

TEST(ImuPreintegrationCost, JacobiansMatchNumericDifferentiation) {
  ImuBias bias;
  bias.gyro_rad_s = Eigen::Vector3d(0.02, 0.01, -0.03);
  bias.accel_m_s2 = Eigen::Vector3d(0.2, -0.1, 0.1);
  const Interval in = make_interval(bias, ImuBias{});
  const std::unique_ptr<ceres::CostFunction> cost(make_imu_preintegration_cost(in.pre));
  // Away from the optimum so every term contributes.
  testing::TrueState sj = in.sj;
  sj.rotation = (sj.rotation * so3::exp_quaternion(Eigen::Vector3d(0.05, -0.02, 0.03))).normalized();
  sj.velocity += Eigen::Vector3d(0.1, -0.2, 0.05);
  sj.position += Eigen::Vector3d(0.03, 0.01, -0.02);
  // The whitened residuals are large (sqrt information ~1e3-1e4); compare relative to that scale.
  expect_jacobians_match_numeric(*cost, imu_blocks(in.si, sj, bias), 1e-4);
}

TEST(BiasRandomWalkCost, WhitensBiasChangeByDensityAndInterval) {
  ImuNoiseOptions noise;
  noise.gyro_bias_random_walk_rad_s2_sqrt_hz = 1e-4;
  noise.accel_bias_random_walk_m_s3_sqrt_hz = 1e-3;
  const std::unique_ptr<ceres::CostFunction> cost(make_bias_random_walk_cost(noise, 0.25));
  const Blocks blocks = {{0, 0, 0, 0, 0, 0}, {1e-4, 0, 0, 0, 0, 2e-3}};
  const std::vector<double> r = residual(*cost, blocks);
  EXPECT_NEAR(r[0], 1e-4 / (1e-4 * 0.5), 1e-9);
  EXPECT_NEAR(r[5], 2e-3 / (1e-3 * 0.5), 1e-9);
  expect_jacobians_match_numeric(*cost, blocks, 1e-6);
}

TEST(TrackVelocity, LeverArmAddsRotationalVelocityOfTheImuPoint) {
  // IMU 0.5 m ahead of the base origin, robot turning on the spot at 1 rad/s about z.
  const Rigid3d T_base_imu(Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Quaterniond::Identity());
  const Eigen::Vector3d u = imu_velocity_in_base_from_tracks(-0.2, 0.2, Eigen::Vector3d(0, 0, 1.0), T_base_imu);
  EXPECT_NEAR(u.x(), 0.0, 1e-12);
  EXPECT_NEAR(u.y(), 0.5, 1e-12);
  // Straight drive with a rotated IMU: the base forward speed stays along base x.
  const Rigid3d rotated(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())));
  const Eigen::Vector3d straight = imu_velocity_in_base_from_tracks(1.0, 1.2, Eigen::Vector3d::Zero(), rotated);
  EXPECT_NEAR((straight - Eigen::Vector3d(1.1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(TrackVelocityCost, VanishesForConsistentStateAndJacobiansMatchNumeric) {
  TrackVelocityOptions options;
  options.T_base_imu = Rigid3d(Eigen::Vector3d(0.2, 0.0, 0.4),
                               Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())));
  const Eigen::Quaterniond q_odom_imu(Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.2, -1, 0.5).normalized()));
  const Eigen::Vector3d u(0.9, 0.0, 0.0);
  // v_odom of the IMU consistent with u in base axes.
  const Eigen::Vector3d v_odom = q_odom_imu * (options.T_base_imu.rotation().conjugate() * u);
  const std::unique_ptr<ceres::CostFunction> cost(make_track_velocity_cost(u, options));
  EXPECT_LT(norm(residual(*cost, {quaternion_block(q_odom_imu), vector_block(v_odom)})), 1e-12);
  const Eigen::Vector3d sideways = v_odom + q_odom_imu * (options.T_base_imu.rotation().conjugate() * Eigen::Vector3d(0, 0.02, 0));
  const std::vector<double> r = residual(*cost, {quaternion_block(q_odom_imu), vector_block(sideways)});
  EXPECT_NEAR(r[1], 0.02 / options.lateral_velocity_sigma_m_s, 1e-9);
  expect_jacobians_match_numeric(*cost, {quaternion_block(q_odom_imu), vector_block(sideways)}, 1e-6);
}

TEST(TrackVelocityCost, RejectsNonPositiveSigma) {
  TrackVelocityOptions options;
  options.lateral_velocity_sigma_m_s = 0.0;
  EXPECT_THROW(make_track_velocity_cost(Eigen::Vector3d::Zero(), options), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::estimation
