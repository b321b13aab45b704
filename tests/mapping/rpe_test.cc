#include <gtest/gtest.h>

#include <cmath>

#include "cairn/mapping/evaluation/relative_pose_error.h"

namespace cairn::mapping {
namespace {

Trajectory3d straight(std::size_t n, double step_m, double heading_step_rad) {
  Trajectory3d t;
  Rigid2d pose;
  for (std::size_t i = 0; i < n; ++i) {
    t.push_back({Time::from_seconds(0.5 * static_cast<double>(i)),
                 Rigid3d::from_translation_rpy({pose.translation().x(), pose.translation().y(), 0.0}, 0, 0,
                                               pose.angle_rad())});
    pose = pose * Rigid2d({step_m, 0.0}, heading_step_rad);
  }
  return t;
}

TEST(RelativePoseError, IsZeroForAGloballyShiftedCopy) {
  const Trajectory3d reference = straight(30, 0.5, 0.05);
  Trajectory3d estimate;
  const Rigid3d shift = Rigid3d::from_translation_rpy({10.0, -4.0, 0.0}, 0, 0, 0.7);
  for (const StampedPose3d& p : reference) estimate.push_back({p.stamp, shift * p.T_world_sensor});
  const Result<RelativePoseError> e = relative_pose_error(estimate, reference);
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_EQ(e->pairs, 29U);
  EXPECT_LT(e->translation_m.max, 1e-9);
}

TEST(RelativePoseError, MeasuresAScaleErrorPerStepAndPerDelta) {
  const Trajectory3d reference = straight(21, 1.0, 0.0);
  const Trajectory3d estimate = straight(21, 1.1, 0.0);  // 10 % long steps
  RelativePoseErrorOptions o;
  Result<RelativePoseError> e = relative_pose_error(estimate, reference, o);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->translation_m.mean, 0.1, 1e-9);
  o.delta = 10;
  e = relative_pose_error(estimate, reference, o);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->pairs, 11U);
  EXPECT_NEAR(e->translation_m.mean, 1.0, 1e-9);
  EXPECT_NEAR(e->rotation_deg.max, 0.0, 1e-9);
}

TEST(RelativePoseError, TimeWindowPairsPosesSecondsApart) {
  const Trajectory3d reference = straight(21, 1.0, 0.0);  // 0.5 s apart
  const Trajectory3d estimate = straight(21, 1.1, 0.0);
  RelativePoseErrorOptions o;
  o.window_s = 2.0;  // 4 poses apart
  const Result<RelativePoseError> e = relative_pose_error(estimate, reference, o);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->pairs, 17U);
  EXPECT_NEAR(e->translation_m.mean, 0.4, 1e-9);
}

TEST(RelativePoseError, RotationErrorOfAHeadingDrift) {
  const Trajectory3d reference = straight(11, 1.0, 0.0);
  const Trajectory3d estimate = straight(11, 1.0, 0.01);
  const Result<RelativePoseError> e = relative_pose_error(estimate, reference);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->rotation_deg.mean, 0.01 * 180.0 / 3.14159265358979323846, 1e-6);
}

TEST(RelativePoseError, RejectsAZeroDeltaAndTooShortTrajectories) {
  RelativePoseErrorOptions o;
  o.delta = 0;
  EXPECT_FALSE(relative_pose_error(straight(5, 1, 0), straight(5, 1, 0), o).ok());
  o.delta = 5;
  EXPECT_FALSE(relative_pose_error(straight(5, 1, 0), straight(5, 1, 0), o).ok());
}

}  // namespace
}  // namespace cairn::mapping
