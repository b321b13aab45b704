#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_2d.h"
#include "synthetic_scene_2d.h"

namespace cairn::mapping {
namespace {

// A grid with random known cells (some |sdf| beyond tau to check the clamp) over negative and
// positive indices, so block boundaries and floor division are exercised.
TsdfGrid2d random_grid(std::mt19937& rng, CellBox2d& truth_box) {
  TsdfGrid2d grid({0.1, 0.3});
  std::uniform_real_distribution<double> sdf(-0.45, 0.45);
  std::bernoulli_distribution known(0.35);
  bool first = true;
  for (int y = -23; y < 17; ++y) {
    for (int x = -9; x < 30; ++x) {
      if (!known(rng)) continue;
      TsdfCell2d& c = grid.cell({x, y});
      c.sdf_m = static_cast<float>(sdf(rng));
      c.weight = 1.0F;
      const Eigen::Vector2i i(x, y);
      truth_box = first ? CellBox2d{i, i} : CellBox2d{truth_box.min.cwiseMin(i), truth_box.max.cwiseMax(i)};
      first = false;
    }
  }
  grid.cell({40, 40});  // allocated but unknown: must not widen the known box
  return grid;
}

float brute_force_min(const TsdfGrid2d& grid, int height, const Eigen::Vector2i& start) {
  const float tau = static_cast<float>(grid.truncation_distance_m());
  float best = tau;
  for (int dy = 0; dy < (1 << height); ++dy) {
    for (int dx = 0; dx < (1 << height); ++dx) {
      const TsdfCell2d* c = grid.find(start + Eigen::Vector2i(dx, dy));
      if (c != nullptr && c->weight > 0.0F) best = std::min(best, std::min(std::fabs(c->sdf_m), tau));
    }
  }
  return best;
}

TEST(MinAbsTsdfPyramid2d, EveryHeightEqualsTheBruteForceWindowMinimum) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    CellBox2d truth;
    const TsdfGrid2d grid = random_grid(rng, truth);
    const auto box = known_cell_bounds(grid, 10.0);
    ASSERT_TRUE(box.has_value());
    EXPECT_EQ(box->min, truth.min);
    EXPECT_EQ(box->max, truth.max);
    const MinAbsTsdfPyramid2d pyramid(grid, *box, 5);
    for (int h = 0; h < pyramid.num_heights(); ++h) {
      const int margin = (1 << h) + 2;  // also query outside the stored area
      for (int y = box->min.y() - margin; y <= box->max.y() + 2; ++y) {
        for (int x = box->min.x() - margin; x <= box->max.x() + 2; ++x) {
          ASSERT_EQ(pyramid.value(h, {x, y}), brute_force_min(grid, h, {x, y})) << "h=" << h << " x=" << x << " y=" << y;
        }
      }
    }
  }
}

TEST(MinAbsTsdfPyramid2d, KnownCellBoundsIsEmptyForAGridWithoutObservations) {
  TsdfGrid2d grid({0.05, 0.15});
  EXPECT_FALSE(known_cell_bounds(grid, 5.0).has_value());
  grid.cell({3, 3});  // allocated, weight 0
  EXPECT_FALSE(known_cell_bounds(grid, 5.0).has_value());
}

TEST(MinAbsTsdfPyramid2d, RejectsBadHeights) {
  TsdfGrid2d grid({0.05, 0.15});
  grid.cell({0, 0}) = {0.0F, 1.0F};
  const CellBox2d box{{0, 0}, {0, 0}};
  EXPECT_THROW(MinAbsTsdfPyramid2d(grid, box, 0), std::invalid_argument);
  EXPECT_THROW(MinAbsTsdfPyramid2d(grid, box, 17), std::invalid_argument);
}

// Eq. 5.20: the bound of a node never exceeds the score of any leaf below it, and it only gets
// tighter going down (so pruning never drops the optimum).
TEST(MinAbsTsdfPyramid2d, BoundOfEveryNodeIsAtMostEveryLeafScoreInItsSubtree) {
  using namespace cairn::mapping::testing;
  const auto walls = asymmetric_room();
  const TsdfGrid2d grid = build_tsdf(walls, {Rigid2d({0.0, 0.0}, 0.0), Rigid2d({-3.0, -2.0}, 1.0),
                                             Rigid2d({3.5, 1.0}, -2.0)}, {0.05, 0.15});
  const auto box = known_cell_bounds(grid, 20.0);
  ASSERT_TRUE(box.has_value());
  const MinAbsTsdfPyramid2d pyramid(grid, *box, 6);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked_nodes = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Rigid2d pose({2.0 * u(rng), 1.5 * u(rng)}, 3.0 * u(rng));
    const auto points = simulate_scan(walls, pose, 90);
    const Rigid2d guess({pose.translation().x() + 0.3 * u(rng), pose.translation().y() + 0.3 * u(rng)},
                        pose.angle_rad() + 0.1 * u(rng));
    const auto cells = discretize_scan(points, guess, grid.resolution_m());
    for (int h = 1; h < pyramid.num_heights(); ++h) {
      for (int node = 0; node < 4; ++node) {
        const Eigen::Vector2i start(static_cast<int>(20 * u(rng)), static_cast<int>(20 * u(rng)));
        const double bound = mean_pyramid_value(pyramid, h, cells, start);
        const int half = 1 << (h - 1);
        for (int dy = 0; dy < (1 << h); ++dy) {
          for (int dx = 0; dx < (1 << h); ++dx) {
            const double leaf = mean_pyramid_value(pyramid, 0, cells, start + Eigen::Vector2i(dx, dy));
            ASSERT_LE(bound, leaf + 1e-12) << "h=" << h;
          }
        }
        for (const int ox : {0, half}) {
          for (const int oy : {0, half}) {
            ASSERT_LE(bound, mean_pyramid_value(pyramid, h - 1, cells, start + Eigen::Vector2i(ox, oy)) + 1e-12);
          }
        }
        ++checked_nodes;
      }
    }
  }
  EXPECT_EQ(checked_nodes, 6 * 5 * 4);
}

TEST(MinAbsTsdfPyramid2d, CutOffMeanIsExactBelowTheCutoffAndInfiniteAbove) {
  using namespace cairn::mapping::testing;
  const auto walls = asymmetric_room();
  const TsdfGrid2d grid = build_tsdf(walls, {Rigid2d({0.0, 0.0}, 0.0), Rigid2d({-3.0, -2.0}, 1.0)}, {0.05, 0.15});
  const auto box = known_cell_bounds(grid, 20.0);
  ASSERT_TRUE(box.has_value());
  const MinAbsTsdfPyramid2d pyramid(grid, *box, 5);
  const auto cells = discretize_scan(simulate_scan(walls, Rigid2d({0.5, 0.2}, 0.3), 90), Rigid2d({0.5, 0.2}, 0.3),
                                     grid.resolution_m());
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> shift(-60, 60);
  int below = 0;
  int above = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int h = trial % pyramid.num_heights();
    const Eigen::Vector2i offset(shift(rng), shift(rng));
    const double exact = mean_pyramid_value(pyramid, h, cells, offset);
    EXPECT_EQ(mean_pyramid_value_below(pyramid, h, cells, offset, std::numeric_limits<double>::infinity()), exact);
    const double cutoff = 0.05;
    const double cut = mean_pyramid_value_below(pyramid, h, cells, offset, cutoff);
    if (exact < cutoff) {
      EXPECT_EQ(cut, exact);
      ++below;
    } else if (exact > cutoff * 1.001) {
      EXPECT_TRUE(std::isinf(cut));
      ++above;
    }
  }
  EXPECT_GT(below, 0);  // both branches exercised
  EXPECT_GT(above, 0);
}

}  // namespace
}  // namespace cairn::mapping
