#include "cairn/estimation/continuous_trajectory.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace cairn::estimation {
namespace {

Pose3<double> pose(const Eigen::Vector3d& t, double yaw_rad) {
  return {t, Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()))};
}

ContinuousTrajectory<double> two_points() {
  ContinuousTrajectory<double> trajectory;
  EXPECT_TRUE(trajectory.add(Time::from_seconds(1.0), pose(Eigen::Vector3d(0, 0, 0), 0.0)).ok());
  EXPECT_TRUE(trajectory.add(Time::from_seconds(2.0), pose(Eigen::Vector3d(2, -4, 1), 1.2)).ok());
  return trajectory;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }

TEST(ContinuousTrajectory, ReturnsControlPointsAtTheirTimes) {
  const ContinuousTrajectory<double> trajectory = two_points();
  const auto start = trajectory.pose_at(Time::from_seconds(1.0));
  const auto end = trajectory.pose_at(Time::from_seconds(2.0));
  ASSERT_TRUE(start && end);
  EXPECT_LT(start->translation.norm(), 1e-12);
  EXPECT_LT(angle_between(start->rotation, Eigen::Quaterniond::Identity()), 1e-12);
  EXPECT_LT((end->translation - Eigen::Vector3d(2, -4, 1)).norm(), 1e-12);
  EXPECT_LT(angle_between(end->rotation, pose(Eigen::Vector3d::Zero(), 1.2).rotation), 1e-9);
}

TEST(ContinuousTrajectory, InterpolatesPositionLinearlyAndRotationBySlerp) {
  const ContinuousTrajectory<double> trajectory = two_points();
  const auto quarter = trajectory.pose_at(Time::from_seconds(1.25));
  ASSERT_TRUE(quarter);
  EXPECT_LT((quarter->translation - Eigen::Vector3d(0.5, -1.0, 0.25)).norm(), 1e-12);
  EXPECT_LT(angle_between(quarter->rotation, pose(Eigen::Vector3d::Zero(), 0.3).rotation), 1e-9);
  // Same as Eigen's slerp on a general rotation pair.
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0).normalized()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0, 1, 3).normalized()));
  EXPECT_LT(angle_between(slerp(0.37, a, b), a.slerp(0.37, b)), 1e-9);
}

TEST(ContinuousTrajectory, SlerpTakesTheShorterArcWhateverTheQuaternionSign) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond b(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  b.coeffs() = -b.coeffs();
  EXPECT_LT(angle_between(slerp(0.5, a, b), Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))),
            1e-9);
}

TEST(ContinuousTrajectory, DoesNotExtrapolateAndRejectsNonIncreasingTimes) {
  ContinuousTrajectory<double> trajectory = two_points();
  EXPECT_FALSE(trajectory.pose_at(Time::from_seconds(0.999)));
  EXPECT_FALSE(trajectory.pose_at(Time::from_seconds(2.001)));
  EXPECT_FALSE(trajectory.add(Time::from_seconds(2.0), pose(Eigen::Vector3d::Zero(), 0.0)).ok());
  EXPECT_EQ(trajectory.size(), 2U);
  EXPECT_TRUE(trajectory.add(Time::from_seconds(3.0), pose(Eigen::Vector3d(4, 0, 0), 0.0)).ok());
  trajectory.trim_before(Time::from_seconds(2.5));
  EXPECT_EQ(trajectory.size(), 2U);
  EXPECT_TRUE(trajectory.pose_at(Time::from_seconds(2.5)));
}

TEST(ContinuousTrajectory, EvaluatesWithCeresJetsAndGivesInterpolationWeightsAsDerivatives) {
  using Jet = ceres::Jet<double, 6>;
  ContinuousTrajectory<Jet> trajectory;
  Pose3<Jet> a;
  Pose3<Jet> b;
  for (int k = 0; k < 3; ++k) {
    a.translation[k] = Jet(0.0, k);      // d/d(a_k)
    b.translation[k] = Jet(1.0, 3 + k);  // d/d(b_k)
  }
  // Identical rotations: slerp goes through the small-angle branch and must stay finite.
  ASSERT_TRUE(trajectory.add(Time::from_ns(0), a).ok());
  ASSERT_TRUE(trajectory.add(Time::from_ns(1000), b).ok());
  const auto p = trajectory.pose_at(Time::from_ns(250));
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->translation.x().a, 0.25, 1e-12);
  EXPECT_NEAR(p->translation.x().v[0], 0.75, 1e-12);
  EXPECT_NEAR(p->translation.x().v[3], 0.25, 1e-12);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(ceres::isfinite(p->rotation.coeffs()[k]));
  }
}

}  // namespace
}  // namespace cairn::estimation
