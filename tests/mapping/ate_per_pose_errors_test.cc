// The per-pose outputs of ATE and RPE (used by `cairn eval plot`) line up with the poses they belong to.
#include <cmath>

#include <gtest/gtest.h>

#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/relative_pose_error.h"

namespace cairn::mapping {
namespace {

Trajectory3d straight_line(int poses, double step_m, double dt_s) {
  Trajectory3d t;
  for (int i = 0; i < poses; ++i) {
    t.push_back({Time::from_seconds(10.0 + i * dt_s), Rigid3d(Eigen::Vector3d(i * step_m, 0, 0), Eigen::Quaterniond::Identity())});
  }
  return t;
}

TEST(AtePerPoseErrors, PairsNameTheEstimateAndReferencePoseOfEachError) {
  const Trajectory3d reference = straight_line(20, 0.1, 0.1);
  Trajectory3d estimate;
  // Every other reference stamp, the pose at index 6 displaced 0.3 m sideways (no alignment).
  for (int i = 0; i < 20; i += 2) estimate.push_back(reference[i]);
  estimate[3].T_world_sensor = Rigid3d(reference[6].T_world_sensor.translation() + Eigen::Vector3d(0, 0.3, 0),
                                       Eigen::Quaterniond::Identity());
  AbsoluteTrajectoryErrorOptions options;
  options.alignment = AlignmentKind::kNone;
  options.association.mode = TrajectoryAssociation::kByStamp;
  const Result<AbsoluteTrajectoryError> e = absolute_trajectory_error(estimate, reference, options);
  ASSERT_TRUE(e.ok()) << e.error().message;
  ASSERT_EQ(e->pairs.size(), 10U);
  ASSERT_EQ(e->translation_errors_m.size(), 10U);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(e->pairs[k].first, k);
    EXPECT_EQ(e->pairs[k].second, 2 * k);
    EXPECT_NEAR(e->translation_errors_m[k], k == 3 ? 0.3 : 0.0, 1e-9) << k;
  }
}

TEST(RpePerPairErrors, EachErrorCarriesTheStartOfItsWindow) {
  const Trajectory3d reference = straight_line(20, 0.1, 0.1);
  Trajectory3d estimate = reference;
  for (std::size_t i = 10; i < estimate.size(); ++i) {  // a 0.2 m jump between poses 9 and 10
    estimate[i].T_world_sensor = Rigid3d(estimate[i].T_world_sensor.translation() + Eigen::Vector3d(0.2, 0, 0),
                                         Eigen::Quaterniond::Identity());
  }
  RelativePoseErrorOptions options;
  options.delta = 3;
  const Result<RelativePoseError> e = relative_pose_error(estimate, reference, options);
  ASSERT_TRUE(e.ok()) << e.error().message;
  ASSERT_EQ(e->translation_errors_m.size(), e->pairs);
  ASSERT_EQ(e->pair_start_estimates.size(), e->pairs);
  for (std::size_t k = 0; k < e->pairs; ++k) {
    const std::size_t start = e->pair_start_estimates[k];
    EXPECT_EQ(start, k);
    const bool spans_jump = start <= 9 && start + 3 >= 10;
    EXPECT_NEAR(e->translation_errors_m[k], spans_jump ? 0.2 : 0.0, 1e-9) << k;
  }
}

}  // namespace
}  // namespace cairn::mapping
