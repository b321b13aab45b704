#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cairn/mapping/evaluation/odometry_degradation.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Rigid2d> straight_line(std::size_t n, double step_m) {
  std::vector<Rigid2d> poses;
  for (std::size_t i = 0; i < n; ++i) poses.emplace_back(Eigen::Vector2d(1.0 + step_m * static_cast<double>(i), 2.0), 0.0);
  return poses;
}

TEST(OdometryDegradation, AStraightLineGainsTheExpectedHeadingDriftAndLength) {
  const std::vector<Rigid2d> truth = straight_line(101, 0.1);  // 10 m along x
  OdometryDegradationOptions o;
  o.scale_error = 0.03;
  o.heading_bias_deg_per_m = 1.0;
  const std::vector<Rigid2d> degraded = degrade_odometry(truth, o);
  ASSERT_EQ(degraded.size(), truth.size());
  EXPECT_NEAR(degraded.back().angle_rad(), 10.0 * kDeg, 1e-9);
  double length = 0.0;
  for (std::size_t i = 1; i < degraded.size(); ++i) length += (degraded[i].translation() - degraded[i - 1].translation()).norm();
  EXPECT_NEAR(length, 10.3, 1e-9);
  // Drifting left: the end point lies at y > 2 by about L^2/2 * bias (small-angle arc).
  EXPECT_NEAR(degraded.back().translation().y() - 2.0, 0.5 * 10.3 * 10.0 * kDeg, 0.05);
  EXPECT_EQ(degraded.front().translation(), truth.front().translation());
}

TEST(OdometryDegradation, ZeroErrorsReproduceTheInput) {
  std::vector<Rigid2d> truth;
  Rigid2d p({3.0, -1.0}, 0.4);
  for (int i = 0; i < 50; ++i) {
    truth.push_back(p);
    p = p * Rigid2d({0.2, 0.01 * i}, 0.1 - 0.005 * i);
  }
  OdometryDegradationOptions o;
  o.scale_error = 0.0;
  o.heading_bias_deg_per_m = 0.0;
  const std::vector<Rigid2d> same = degrade_odometry(truth, o);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((same[i].translation() - truth[i].translation()).norm(), 1e-9);
    EXPECT_NEAR(std::remainder(same[i].angle_rad() - truth[i].angle_rad(), 2 * std::numbers::pi), 0.0, 1e-9);
  }
}

TEST(OdometryDegradation, NoiseIsReproducibleForASeedAndDiffersAcrossSeeds) {
  const std::vector<Rigid2d> truth = straight_line(50, 0.2);
  OdometryDegradationOptions o;
  o.heading_noise_deg_per_sqrt_m = 0.5;
  o.translation_noise_fraction = 0.01;
  o.seed = 7;
  const std::vector<Rigid2d> a = degrade_odometry(truth, o);
  const std::vector<Rigid2d> b = degrade_odometry(truth, o);
  o.seed = 8;
  const std::vector<Rigid2d> c = degrade_odometry(truth, o);
  EXPECT_EQ(a.back().translation(), b.back().translation());
  EXPECT_NE(a.back().translation(), c.back().translation());
}

}  // namespace
}  // namespace cairn::mapping
