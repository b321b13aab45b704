#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"
#include "cairn/mapping/constraint_search/constraint_search_pool.h"
#include "cairn/mapping/tsdf2d/tsdf_scan_matcher_2d.h"
#include "synthetic_scene_2d.h"

namespace cairn::mapping {
namespace {

using namespace cairn::mapping::testing;
constexpr double kDeg = std::numbers::pi / 180.0;

double angle_error(const Rigid2d& a, const Rigid2d& b) { return std::fabs((a.inverse() * b).angle_rad()); }

class RoomSubmap : public ::testing::Test {
 protected:
  RoomSubmap()
      : grid_(build_tsdf(walls_,
                         {Rigid2d({0.0, 0.0}, 0.0), Rigid2d({-3.0, -2.0}, 0.8), Rigid2d({3.5, 1.0}, -2.0),
                          Rigid2d({-3.8, 2.8}, 2.5), Rigid2d({3.8, -2.6}, 3.0)},
                         {0.05, 0.15})) {}
  std::vector<Wall> walls_ = asymmetric_room();
  TsdfGrid2d grid_;
};

// Small windows so the exhaustive reference stays cheap; depths 3 and 7 exercise windows that are and
// are not a multiple of the top node size.
TEST_F(RoomSubmap, BranchAndBoundFindsTheSameOptimumAsExhaustiveSearch) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const int depth : {3, 7}) {
    BranchAndBoundMatcher2dOptions options;
    options.linear_search_window_m = 0.4;
    options.angular_search_window_deg = 6.0;
    options.angular_step_deg = 1.0;
    options.depth = depth;
    options.prune_with_acceptance_threshold = false;  // find the optimum even when it is not accepted
    options.refine = false;
    const BranchAndBoundMatcher2d matcher(grid_, options);
    for (int trial = 0; trial < 5; ++trial) {
      const Rigid2d truth({2.5 * u(rng), 2.0 * u(rng)}, std::numbers::pi * u(rng));
      const auto points = simulate_scan(walls_, truth, 180);
      const Rigid2d guess({truth.translation().x() + 0.3 * u(rng), truth.translation().y() + 0.3 * u(rng)},
                          truth.angle_rad() + 5.0 * kDeg * u(rng));
      const auto bnb = matcher.match(points, guess);
      const auto exhaustive = matcher.match_exhaustive(points, guess);
      ASSERT_TRUE(bnb.ok() && exhaustive.ok());
      EXPECT_EQ(bnb->score, exhaustive->score) << "depth " << depth << " trial " << trial;
      EXPECT_LT(bnb->leaves_evaluated, exhaustive->leaves_evaluated);
      EXPECT_EQ(exhaustive->leaves_evaluated, 17u * 17u * 13u);
      // Ties aside, both name the same leaf; at least the B&B leaf must score the optimum.
      const auto cells = discretize_scan(points, bnb->T_submap_sensor_discrete, grid_.resolution_m());
      EXPECT_NEAR(mean_pyramid_value(matcher.pyramid(), 0, cells, {0, 0}), exhaustive->score, 1e-6);
    }
  }
}

TEST_F(RoomSubmap, PruningWithTheAcceptanceThresholdKeepsAnAcceptableOptimum) {
  BranchAndBoundMatcher2dOptions options;
  options.linear_search_window_m = 0.5;
  options.angular_search_window_deg = 8.0;
  options.angular_step_deg = 1.0;
  options.refine = false;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  const Rigid2d truth({0.7, -0.4}, 0.6);
  const auto points = simulate_scan(walls_, truth, 180);
  const Rigid2d guess({1.0, -0.2}, 0.6 + 6.0 * kDeg);
  const auto bnb = matcher.match(points, guess);
  const auto exhaustive = matcher.match_exhaustive(points, guess);
  ASSERT_TRUE(bnb.ok() && exhaustive.ok());
  ASSERT_LE(exhaustive->score, options.max_mean_abs_tsdf_m);
  EXPECT_EQ(bnb->score, exhaustive->score);
  EXPECT_TRUE(bnb->accepted);
}

TEST_F(RoomSubmap, RecoversALargeOffsetTheLocalScanMatcherAloneCannot) {
  const Rigid2d truth({0.4, 0.9}, 0.3);
  const auto points = simulate_scan(walls_, truth, 360);
  const Rigid2d guess(truth.translation() + Eigen::Vector2d(0.8, -0.6), truth.angle_rad() + 15.0 * kDeg);

  const TsdfScanMatcher2d local({});
  const auto local_only = local.match(grid_, points, guess);
  if (local_only.ok()) {
    EXPECT_GT((local_only->T_map_sensor.translation() - truth.translation()).norm(), 0.3);
  }

  BranchAndBoundMatcher2dOptions options;
  options.linear_search_window_m = 1.5;
  options.angular_search_window_deg = 20.0;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  const auto m = matcher.match(points, guess);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(m->accepted) << "score " << m->score << " overlap " << m->overlap_fraction;
  EXPECT_TRUE(m->refined);
  EXPECT_LT((m->T_submap_sensor_discrete.translation() - truth.translation()).norm(), 0.08);
  EXPECT_LT(angle_error(m->T_submap_sensor_discrete, truth), 1.0 * kDeg);
  EXPECT_LT((m->T_submap_sensor.translation() - truth.translation()).norm(), 0.03);
  EXPECT_LT(angle_error(m->T_submap_sensor, truth), 0.5 * kDeg);
}

TEST_F(RoomSubmap, RejectsAScanFromADifferentRoom) {
  const auto corridor = corridor_with_alcoves();
  const auto points = simulate_scan(corridor, Rigid2d({0.0, 0.0}, 0.0), 360);
  BranchAndBoundMatcher2dOptions options;
  options.linear_search_window_m = 1.5;
  options.angular_search_window_deg = 20.0;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  const auto m = matcher.match(points, Rigid2d({0.0, 0.0}, 0.0));
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(m->accepted);
  // Without the threshold the best leaf is still found, and it is clearly worse than a true match.
  options.prune_with_acceptance_threshold = false;
  const BranchAndBoundMatcher2d unpruned(grid_, options);
  const auto best = unpruned.match(points, Rigid2d({0.0, 0.0}, 0.0));
  ASSERT_TRUE(best.ok());
  EXPECT_FALSE(best->accepted);
  EXPECT_GT(best->score, options.max_mean_abs_tsdf_m);
}

TEST_F(RoomSubmap, RelocalisesOverTheWholeSubmapWithoutAnEstimate) {
  const Rigid2d truth({-2.0, -0.5}, -2.2);
  const auto points = simulate_scan(walls_, truth, 360);
  BranchAndBoundMatcher2dOptions options;
  options.angular_step_deg = 1.0;  // coarse rotations keep the global search quick
  options.max_mean_abs_tsdf_m = 0.06;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  const auto m = matcher.match_full_submap(points);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->accepted) << "score " << m->score;
  EXPECT_LT((m->T_submap_sensor.translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(angle_error(m->T_submap_sensor, truth), 1.0 * kDeg);
}

TEST_F(RoomSubmap, ConcurrentMatchesOnWorkerThreadsAgreeWithSerialOnes) {
  BranchAndBoundMatcher2dOptions options;
  options.linear_search_window_m = 0.6;
  options.angular_search_window_deg = 10.0;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  std::vector<std::vector<Eigen::Vector2d>> scans;
  std::vector<Rigid2d> guesses;
  for (int i = 0; i < 6; ++i) {
    const Rigid2d truth({-2.0 + 0.8 * i, 0.3 * (i % 3) - 0.3}, 0.5 * i);
    scans.push_back(simulate_scan(walls_, truth, 180));
    guesses.emplace_back(truth.translation() + Eigen::Vector2d(0.25, -0.2), truth.angle_rad() + 4.0 * kDeg);
  }
  std::vector<double> parallel_scores(scans.size(), -1.0);
  {
    ConstraintSearchPool pool({3, 16});
    for (std::size_t i = 0; i < scans.size(); ++i) {
      ASSERT_TRUE(pool.submit([&, i] {
        const auto m = matcher.match(scans[i], guesses[i]);
        parallel_scores[i] = m.ok() ? m->score : -2.0;
      }));
    }
    pool.wait_idle();
  }
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const auto serial = matcher.match(scans[i], guesses[i]);
    ASSERT_TRUE(serial.ok());
    EXPECT_EQ(parallel_scores[i], serial->score);
    EXPECT_TRUE(serial->accepted);
  }
}

TEST_F(RoomSubmap, ExplicitWindowBoundsTheSearch) {
  const Rigid2d truth({-1.0, 0.5}, 0.3);
  const auto points = simulate_scan(walls_, truth, 360);
  BranchAndBoundMatcher2dOptions options;
  options.linear_search_window_m = 1.5;
  options.angular_search_window_deg = 20.0;
  const BranchAndBoundMatcher2d matcher(grid_, options);
  const Rigid2d seed(truth.translation() + Eigen::Vector2d(0.8, 0.0), truth.angle_rad());  // 0.8 m off
  const auto wide = matcher.match(points, seed, 1.0, 5.0);
  ASSERT_TRUE(wide.ok());
  EXPECT_TRUE(wide->accepted);
  EXPECT_LT((wide->T_submap_sensor.translation() - truth.translation()).norm(), 0.05);
  // A window that does not reach the truth cannot find it: the best leaf stays inside the window.
  const auto narrow = matcher.match(points, seed, 0.3, 5.0);
  ASSERT_TRUE(narrow.ok());
  if (narrow->score < std::numeric_limits<double>::infinity()) {
    EXPECT_LE((narrow->T_submap_sensor_discrete.translation() - seed.translation()).lpNorm<Eigen::Infinity>(),
              0.3 + grid_.resolution_m());
  }
  EXPECT_GT((narrow->T_submap_sensor_discrete.translation() - truth.translation()).norm(), 0.3);
  // The default window is the options' one.
  const auto by_options = matcher.match(points, seed);
  const auto explicit_options = matcher.match(points, seed, 1.5, 20.0);
  ASSERT_TRUE(by_options.ok() && explicit_options.ok());
  EXPECT_EQ(by_options->score, explicit_options->score);
  EXPECT_FALSE(matcher.match(points, seed, -1.0, 5.0).ok());
}

TEST_F(RoomSubmap, ReportsAnErrorForAScanWithoutFinitePoints) {
  const BranchAndBoundMatcher2d matcher(grid_, {});
  const std::vector<Eigen::Vector2d> none;
  EXPECT_FALSE(matcher.match(none, Rigid2d()).ok());
  const std::vector<Eigen::Vector2d> nan{{std::nan(""), 1.0}};
  EXPECT_FALSE(matcher.match_full_submap(nan).ok());
}

TEST(BranchAndBoundMatcher2d, RejectsBadOptionsAndEmptySubmaps) {
  TsdfGrid2d empty({0.05, 0.15});
  EXPECT_THROW(BranchAndBoundMatcher2d(empty, {}), std::invalid_argument);
  TsdfGrid2d grid({0.05, 0.15});
  grid.cell({0, 0}) = {0.0F, 1.0F};
  BranchAndBoundMatcher2dOptions bad;
  bad.depth = 0;
  EXPECT_THROW(BranchAndBoundMatcher2d(grid, bad), std::invalid_argument);
  bad = {};
  bad.max_mean_abs_tsdf_m = 0.0;
  EXPECT_THROW(BranchAndBoundMatcher2d(grid, bad), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
