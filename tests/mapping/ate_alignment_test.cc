#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cairn/mapping/evaluation/absolute_trajectory_error.h"

namespace cairn::mapping {
namespace {

Trajectory3d wiggly_path(std::size_t n, bool spatial) {
  Trajectory3d t;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 0.1 * static_cast<double>(i);
    t.push_back({Time::from_seconds(s), Rigid3d::from_translation_rpy({3.0 * std::cos(s), 2.0 * std::sin(1.3 * s),
                                                                       spatial ? 0.5 * std::sin(0.7 * s) : 0.0},
                                                                      0.0, 0.0, s)});
  }
  return t;
}

Trajectory3d transformed(const Trajectory3d& t, const Rigid3d& T) {
  Trajectory3d out;
  for (const StampedPose3d& p : t) out.push_back({p.stamp, T * p.T_world_sensor});
  return out;
}

TEST(AteAlignment, Se2RecoversAKnownRotationAndTranslation) {
  const Trajectory3d reference = wiggly_path(100, false);
  const Rigid3d T_est_ref = Rigid3d::from_translation_rpy({5.0, -7.0, 0.0}, 0.0, 0.0, 1.1);
  const Trajectory3d estimate = transformed(reference, T_est_ref);
  const Result<AbsoluteTrajectoryError> e = absolute_trajectory_error(estimate, reference);
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_LT(e->translation_m.max, 1e-9);
  EXPECT_LT(e->rotation_deg.max, 1e-6);
  const Rigid3d expected = T_est_ref.inverse();
  EXPECT_LT((e->T_reference_estimate.translation() - expected.translation()).norm(), 1e-9);
  EXPECT_NEAR(yaw_of(e->T_reference_estimate.rotation()), yaw_of(expected.rotation()), 1e-9);
}

TEST(AteAlignment, Se3RecoversATiltedTransform) {
  const Trajectory3d reference = wiggly_path(80, true);
  const Rigid3d T = Rigid3d::from_translation_rpy({1.0, 2.0, -3.0}, 0.3, -0.2, 2.0);
  AbsoluteTrajectoryErrorOptions o;
  o.alignment = AlignmentKind::kSe3;
  const Result<AbsoluteTrajectoryError> e = absolute_trajectory_error(transformed(reference, T), reference, o);
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_LT(e->translation_m.rmse, 1e-9);
  EXPECT_LT(e->rotation_deg.max, 1e-6);
}

TEST(AteAlignment, ReportsAConstantOffsetThatAlignmentCannotRemove) {
  // Every second pose pushed 0.1 m sideways: alignment cannot absorb it; errors are about 0.05-0.1 m.
  const Trajectory3d reference = wiggly_path(200, false);
  Trajectory3d estimate = reference;
  for (std::size_t i = 0; i < estimate.size(); i += 2) {
    estimate[i].T_world_sensor = Rigid3d::from_translation_rpy({0.0, 0.1, 0.0}, 0, 0, 0) * estimate[i].T_world_sensor;
  }
  const Result<AbsoluteTrajectoryError> e = absolute_trajectory_error(estimate, reference);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->translation_m.rmse, 0.05, 0.01);
  EXPECT_NEAR(e->translation_m.max, 0.05, 0.02);
  EXPECT_GE(e->translation_m.p95, e->translation_m.median);
}

TEST(AteAlignment, AssociatesByStampWhenSizesDiffer) {
  const Trajectory3d reference = wiggly_path(50, false);
  Trajectory3d estimate;
  for (std::size_t i = 0; i < reference.size(); i += 5) estimate.push_back(reference[i]);
  estimate.push_back({Time::from_seconds(1000.0), Rigid3d::identity()});  // no reference pose near it
  const Result<AbsoluteTrajectoryError> e = absolute_trajectory_error(estimate, reference);
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_EQ(e->association, TrajectoryAssociation::kByStamp);
  EXPECT_EQ(e->unmatched, 1U);
  EXPECT_EQ(e->translation_m.count, 10U);
  EXPECT_LT(e->translation_m.max, 1e-9);
}

TEST(AteAlignment, IndexAssociationNeedsEqualSizes) {
  AbsoluteTrajectoryErrorOptions o;
  o.association.mode = TrajectoryAssociation::kByIndex;
  EXPECT_FALSE(absolute_trajectory_error(wiggly_path(10, false), wiggly_path(11, false), o).ok());
}

}  // namespace
}  // namespace cairn::mapping
