#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cairn/mapping/evaluation/pose_relations.h"
#include "cairn/mapping/evaluation/relative_displacement_error.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Time at(double s) { return Time::from_seconds(s); }

// Estimated trajectory whose k-th step differs from the reference step (1 m straight, no turn) by
// extra_m metres along the motion and extra_deg of turn; composed, so later poses drift.
Trajectory2d drifting_estimate(const std::vector<double>& extra_m, const std::vector<double>& extra_deg) {
  Trajectory2d t{{at(0.0), Rigid2d::identity()}};
  for (std::size_t k = 0; k < extra_m.size(); ++k) {
    const Rigid2d step({1.0 + extra_m[k], 0.0}, extra_deg[k] * kDeg);
    t.push_back({at(static_cast<double>(k + 1)), t.back().T_world_sensor * step});
  }
  return t;
}

std::vector<PoseRelation2d> unit_step_relations(std::size_t n) {
  std::vector<PoseRelation2d> r;
  for (std::size_t k = 0; k < n; ++k) {
    r.push_back({at(static_cast<double>(k)), at(static_cast<double>(k + 1)), Rigid2d({1.0, 0.0}, 0.0)});
  }
  return r;
}

TEST(RelativeDisplacementError, MatchesHandComputedMeansAndPopulationStd) {
  const Trajectory2d estimate = drifting_estimate({0.1, 0.2, 0.3, 0.4}, {1.0, -2.0, 3.0, -4.0});
  const auto relations = unit_step_relations(4);
  const auto result = evaluate_relations(estimate, relations);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const RelativeDisplacementStats& s = result->stats;
  EXPECT_EQ(s.relations, 4U);
  EXPECT_NEAR(s.translational_abs_m.mean, 0.25, 1e-12);
  EXPECT_NEAR(s.translational_abs_m.stddev, std::sqrt(0.0125), 1e-12);
  EXPECT_NEAR(s.translational_sq_m2.mean, 0.075, 1e-12);
  EXPECT_NEAR(s.translational_sq_m2.stddev, std::sqrt(0.003225), 1e-12);
  EXPECT_NEAR(s.rotational_abs_deg.mean, 2.5, 1e-9);
  EXPECT_NEAR(s.rotational_abs_deg.stddev, std::sqrt(1.25), 1e-9);
  EXPECT_NEAR(s.rotational_sq_deg2.mean, 7.5, 1e-8);  // (1 + 4 + 9 + 16) / 4
  // squares 1 4 9 16, mean 7.5: deviations 6.5 3.5 1.5 8.5 -> variance 129 / 4
  EXPECT_NEAR(s.rotational_sq_deg2.stddev, std::sqrt(129.0 / 4.0), 1e-8);
}

TEST(RelativeDisplacementError, PerfectEstimateInAnotherWorldFrameHasZeroError) {
  const Trajectory2d reference = drifting_estimate({0.0, 0.5, -0.2, 0.1}, {10.0, -30.0, 45.0, 90.0});
  const Rigid2d T_other_world({12.0, -7.0}, 2.0);
  Trajectory2d moved = reference;
  for (StampedPose2d& p : moved) p.T_world_sensor = T_other_world * p.T_world_sensor;
  for (std::size_t step : {1U, 2U, 3U}) {
    const auto relations = relations_from_trajectory(reference, step);
    ASSERT_EQ(relations.size(), reference.size() - step);
    const auto result = evaluate_relations(moved, relations);
    ASSERT_TRUE(result.ok()) << result.error().message;
    EXPECT_NEAR(result->stats.translational_abs_m.mean, 0.0, 1e-12);
    EXPECT_NEAR(result->stats.rotational_abs_deg.mean, 0.0, 1e-9);
  }
}

TEST(RelativeDisplacementError, WrapsRotationErrorAcrossPlusMinusPi) {
  const RelationError e = relation_error(Rigid2d({0.0, 0.0}, 179.0 * kDeg), Rigid2d({0.0, 0.0}, -179.0 * kDeg));
  EXPECT_NEAR(e.rotational_deg, 2.0, 1e-9);
  EXPECT_NEAR(e.translational_m, 0.0, 1e-12);
}

TEST(RelativeDisplacementError, TranslationErrorIsMeasuredInTheReferenceFrame) {
  // Reference: 1 m forward then a 90 degree turn; estimate 1.1 m forward with the same turn.
  const RelationError e = relation_error(Rigid2d({1.1, 0.0}, 0.5 * std::numbers::pi), Rigid2d({1.0, 0.0}, 0.5 * std::numbers::pi));
  EXPECT_NEAR(e.translational_m, 0.1, 1e-12);
  EXPECT_NEAR(e.rotational_deg, 0.0, 1e-9);
}

TEST(RelativeDisplacementError, MatchesStampsWithinToleranceAndRejectsUnmatched) {
  Trajectory2d estimate = drifting_estimate({0.0, 0.0}, {0.0, 0.0});
  estimate[1].stamp = at(1.0004);  // within the 1 ms default
  const auto relations = unit_step_relations(2);
  ASSERT_TRUE(evaluate_relations(estimate, relations).ok());

  estimate[1].stamp = at(1.01);
  const auto strict = evaluate_relations(estimate, relations);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().message.find("relation 1"), std::string::npos) << strict.error().message;

  RelationEvaluationOptions lenient;
  lenient.skip_unmatched = true;
  const auto skipped = evaluate_relations(estimate, relations, lenient);
  ASSERT_TRUE(skipped.ok());
  EXPECT_EQ(skipped->unmatched, 2U);
  EXPECT_EQ(skipped->stats.relations, 0U);
}

TEST(RelativeDisplacementError, RejectsDuplicateStampsAndEmptyTrajectory) {
  Trajectory2d estimate = drifting_estimate({0.0, 0.0}, {0.0, 0.0});
  estimate[2].stamp = estimate[1].stamp;
  EXPECT_FALSE(evaluate_relations(estimate, unit_step_relations(1)).ok());
  EXPECT_FALSE(evaluate_relations(Trajectory2d{}, unit_step_relations(1)).ok());
}

TEST(RelativeDisplacementError, IndexAssociationEqualsStampAssociation) {
  const Trajectory2d reference = drifting_estimate({0.0, 0.0, 0.0, 0.0, 0.0}, {5.0, 5.0, 5.0, 5.0, 5.0});
  const Trajectory2d estimate = drifting_estimate({0.05, -0.02, 0.1, 0.0, 0.03}, {4.0, 6.0, 5.5, 5.0, 3.0});
  for (std::size_t step : {1U, 2U}) {
    const auto by_index = evaluate_relations_by_index(estimate, reference, step);
    const auto by_stamp = evaluate_relations(estimate, relations_from_trajectory(reference, step));
    ASSERT_TRUE(by_index.ok());
    ASSERT_TRUE(by_stamp.ok());
    EXPECT_EQ(by_index->stats.relations, by_stamp->stats.relations);
    EXPECT_NEAR(by_index->stats.translational_abs_m.mean, by_stamp->stats.translational_abs_m.mean, 1e-12);
    EXPECT_NEAR(by_index->stats.rotational_sq_deg2.mean, by_stamp->stats.rotational_sq_deg2.mean, 1e-9);
    EXPECT_GT(by_index->stats.translational_abs_m.mean, 0.0);
  }
  EXPECT_FALSE(evaluate_relations_by_index(estimate, reference, 0).ok());
  EXPECT_FALSE(evaluate_relations_by_index(Trajectory2d(2), reference, 1).ok());
}

TEST(PoseRelations, ParsesBenchmarkLinesAndRoundTrips) {
  const std::string text =
      "# t1 t2 x y z roll pitch yaw\n"
      "1214383.887324 1214384.262174 0.25 -0.01 0 0 0 0.015\n"
      "\n"
      "1214384.262174 1214385.111 1.0e-1 2 0 0 0 -3.1\r\n";
  const auto parsed = parse_pose_relations(text);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  ASSERT_EQ(parsed->size(), 2U);
  EXPECT_EQ((*parsed)[0].first_stamp.ns(), 1214383887324000);
  EXPECT_DOUBLE_EQ((*parsed)[0].T_first_second.translation().x(), 0.25);
  EXPECT_DOUBLE_EQ((*parsed)[0].T_first_second.angle_rad(), 0.015);
  EXPECT_DOUBLE_EQ((*parsed)[1].T_first_second.angle_rad(), -3.1);

  const auto again = parse_pose_relations(format_pose_relations(*parsed));
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->size(), 2U);
  EXPECT_EQ((*again)[1].second_stamp.ns(), (*parsed)[1].second_stamp.ns());
  EXPECT_NEAR((*again)[1].T_first_second.translation().y(), 2.0, 1e-9);
}

TEST(PoseRelations, RejectsMalformedLinesWithLineNumber) {
  const auto short_line = parse_pose_relations("1 2 0 0 0 0 0 0\n1 2 3\n");
  ASSERT_FALSE(short_line.ok());
  EXPECT_NE(short_line.error().message.find("line 2"), std::string::npos) << short_line.error().message;
  const auto word = parse_pose_relations("1 2 0 0 0 zero 0 0\n");
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.error().message.find("'zero'"), std::string::npos);
  EXPECT_FALSE(parse_pose_relations("1 2 0 0 0 0 0 0 9\n").ok());
  EXPECT_FALSE(read_pose_relations_file("/nonexistent/cairn.relations").ok());
}

}  // namespace
}  // namespace cairn::mapping
