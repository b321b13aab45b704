#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cairn/drivers/carmen/carmen_log_reader.h"
#include "cairn/mapping/evaluation/pose_relations.h"
#include "cairn/mapping/evaluation/relative_displacement_error.h"

namespace cairn {
namespace {

using mapping::Trajectory2d;

struct LogTrajectories {
  Trajectory2d reference;       // FLASER pose fields (the published corrected solution)
  Trajectory2d reference_echo;  // ODOM line written after each scan (repeats the reference)
  Trajectory2d odometry;        // last raw ODOM before each scan, by file order
};

bool load(const std::string& name, LogTrajectories& out) {
  const std::string path =
      std::string(CAIRN_SHARED_DATA_DIR) + "/radish-corrected-carmen-2d/" + name + "-corrected.log.gz";
  if (!std::filesystem::exists(path)) return false;
  const auto log = drivers::read_carmen_log(path);
  EXPECT_TRUE(log.ok()) << log.error().message;
  if (!log.ok()) return false;
  for (std::size_t i = 0; i < log->scans.size(); ++i) {
    const drivers::CarmenLaser& s = log->scans[i];
    out.reference.push_back({s.scan.stamp, s.laser_pose});
    out.reference_echo.push_back({s.scan.stamp, log->reference_odometry[i].pose});
    const std::size_t before = log->odometry_before_scan[i];
    const Rigid2d odom = before == 0 ? Rigid2d::identity() : log->odometry[before - 1].pose;
    out.odometry.push_back({s.scan.stamp, odom});
  }
  return true;
}

void print(const char* log, const char* what, std::size_t step, const mapping::RelativeDisplacementStats& s) {
  std::printf("%-13s %-10s step %2zu: n=%5zu  trans %.4f +- %.4f m  (sq %.5f +- %.5f m2)  rot %.3f +- %.3f deg  (sq %.3f +- %.3f deg2)\n",
              log, what, step, s.relations, s.translational_abs_m.mean, s.translational_abs_m.stddev,
              s.translational_sq_m2.mean, s.translational_sq_m2.stddev, s.rotational_abs_deg.mean,
              s.rotational_abs_deg.stddev, s.rotational_sq_deg2.mean, s.rotational_sq_deg2.stddev);
}

class RadishRelations : public ::testing::TestWithParam<const char*> {};

TEST_P(RadishRelations, ReferenceScoresZeroAndRawOdometryDoesNot) {
  LogTrajectories t;
  if (!load(GetParam(), t)) GTEST_SKIP() << "missing log " << GetParam();
  for (std::size_t step : {1U, 10U}) {
    const auto self = mapping::evaluate_relations_by_index(t.reference, t.reference, step);
    ASSERT_TRUE(self.ok());
    EXPECT_EQ(self->stats.relations, t.reference.size() - step);
    EXPECT_NEAR(self->stats.translational_abs_m.mean, 0.0, 1e-12);
    EXPECT_NEAR(self->stats.rotational_abs_deg.mean, 0.0, 1e-9);

    const auto echo = mapping::evaluate_relations_by_index(t.reference_echo, t.reference, step);
    ASSERT_TRUE(echo.ok());
    EXPECT_LT(echo->stats.translational_abs_m.mean, 1e-6);
    EXPECT_LT(echo->stats.rotational_abs_deg.mean, 1e-4);

    const auto odom = mapping::evaluate_relations_by_index(t.odometry, t.reference, step);
    ASSERT_TRUE(odom.ok());
    print(GetParam(), "odometry", step, odom->stats);
    // Raw wheel odometry is not the corrected solution: its relative motion differs measurably.
    EXPECT_GT(odom->stats.translational_abs_m.mean, 1e-3);
    EXPECT_GT(odom->stats.rotational_abs_deg.mean, 0.01);
  }
}

TEST_P(RadishRelations, RelationsFileRoundTripGivesTheSameFiguresAsIndexAssociation) {
  LogTrajectories t;
  if (!load(GetParam(), t)) GTEST_SKIP() << "missing log " << GetParam();
  const auto relations = mapping::relations_from_trajectory(t.reference, 10);
  const auto parsed = mapping::parse_pose_relations(mapping::format_pose_relations(relations));
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  const auto by_stamp = mapping::evaluate_relations(t.odometry, *parsed);
  if (!by_stamp.ok()) {
    // csail writes 6 significant digits: many scans share one stamp, so only index association works.
    GTEST_SKIP() << "stamps unusable in this log: " << by_stamp.error().message;
  }
  const auto by_index = mapping::evaluate_relations_by_index(t.odometry, t.reference, 10);
  ASSERT_TRUE(by_index.ok());
  EXPECT_EQ(by_stamp->stats.relations, by_index->stats.relations);
  EXPECT_NEAR(by_stamp->stats.translational_abs_m.mean, by_index->stats.translational_abs_m.mean, 1e-6);
  EXPECT_NEAR(by_stamp->stats.rotational_abs_deg.mean, by_index->stats.rotational_abs_deg.mean, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Shared, RadishRelations, ::testing::Values("intel", "aces", "csail", "freiburg-079"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           std::string n = p.param;
                           for (char& ch : n) if (ch == '-') ch = '_';
                           return n;
                         });

}  // namespace
}  // namespace cairn
