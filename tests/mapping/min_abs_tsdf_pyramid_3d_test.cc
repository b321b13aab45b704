#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kResolution = 0.1;
constexpr double kTau = 0.3;

// Voxels of [lo, hi]^3 (straddling block boundaries and negative indices): unknown, saturated free
// space, or a random distance; a few far-away blocks hold only saturated or unknown voxels.
TsdfGrid3d random_grid(std::mt19937& rng, int lo, int hi) {
  TsdfGrid3d grid({kResolution, kTau});
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int z = lo; z <= hi; ++z) {
    for (int y = lo; y <= hi; ++y) {
      for (int x = lo; x <= hi; ++x) {
        const double kind = u(rng);
        if (kind < 0.3) continue;  // never observed
        TsdfVoxel& v = grid.voxel({x, y, z});
        v.weight = 1.0F;
        // Mostly far from a surface, as in a real map: only a fifth of the voxels are below tau.
        v.sdf_m = kind < 0.85 ? static_cast<float>(kTau) : static_cast<float>((2.0 * u(rng) - 1.0) * kTau);
      }
    }
  }
  grid.voxel({100, 100, 100}) = {static_cast<float>(kTau), 1.0F};  // allocated, saturated
  grid.voxel({-90, 40, 0}) = {0.0F, 0.0F};                           // allocated, unknown
  return grid;
}

// Height-0 values copied into a dense box, so the brute-force minimum does not go through the
// structure under test more than once per voxel.
struct DenseBox {
  Eigen::Vector3i lo;
  int size = 0;
  std::vector<float> values;
  DenseBox(const MinAbsTsdfPyramid3d& pyramid, const Eigen::Vector3i& first, int edge) : lo(first), size(edge) {
    values.resize(static_cast<std::size_t>(edge) * static_cast<std::size_t>(edge) * static_cast<std::size_t>(edge));
    for (int z = 0; z < edge; ++z) {
      for (int y = 0; y < edge; ++y) {
        for (int x = 0; x < edge; ++x) values[index(x, y, z)] = pyramid.value(0, lo + Eigen::Vector3i(x, y, z));
      }
    }
  }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) + static_cast<std::size_t>(size) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(size) * static_cast<std::size_t>(z));
  }
  float min_over_cube(const Eigen::Vector3i& v, int edge) const {
    const Eigen::Vector3i l = v - lo;
    float m = std::numeric_limits<float>::infinity();
    for (int dz = 0; dz < edge; ++dz) {
      for (int dy = 0; dy < edge; ++dy) {
        for (int dx = 0; dx < edge; ++dx) m = std::min(m, values[index(l.x() + dx, l.y() + dy, l.z() + dz)]);
      }
    }
    return m;
  }
};

TEST(MinAbsTsdfPyramid3d, HeightZeroIsTheClampedAbsoluteDistanceRoundedDown) {
  std::mt19937 rng(1);
  const TsdfGrid3d grid = random_grid(rng, -9, 10);
  const MinAbsTsdfPyramid3d pyramid(grid, 1);
  const double step = kTau / 255.0;
  for (int z = -11; z <= 12; ++z) {
    for (int y = -11; y <= 12; ++y) {
      for (int x = -11; x <= 12; ++x) {
        const Eigen::Vector3i v(x, y, z);
        const TsdfVoxel* voxel = grid.find(v);
        const double expected =
            voxel != nullptr && voxel->weight > 0.0F ? std::min(std::fabs(static_cast<double>(voxel->sdf_m)), kTau) : kTau;
        const double got = pyramid.value(0, v);
        ASSERT_LE(got, expected + 1e-7) << x << " " << y << " " << z;
        ASSERT_GT(got, expected - step - 1e-7) << x << " " << y << " " << z;
      }
    }
  }
  EXPECT_FLOAT_EQ(pyramid.value(0, {100, 100, 100}), static_cast<float>(kTau));
  EXPECT_FLOAT_EQ(pyramid.value(0, {-1000, 5, 7}), static_cast<float>(kTau));
}

TEST(MinAbsTsdfPyramid3d, EveryHeightEqualsTheBruteForceMinimumOverItsCube) {
  for (const unsigned seed : {2U, 3U}) {
    std::mt19937 rng(seed);
    const TsdfGrid3d grid = random_grid(rng, -7, 9);
    const MinAbsTsdfPyramid3d pyramid(grid, 5);
    ASSERT_EQ(pyramid.num_heights(), 5);
    const DenseBox dense(pyramid, Eigen::Vector3i::Constant(-8 - 16), 8 + 16 + 10 + 16 + 1);
    for (int h = 1; h < 5; ++h) {
      const int size = 1 << h;
      // The whole region where a cube can reach a stored voxel, plus one voxel of tau around it.
      for (int z = -8 - size; z <= 10; ++z) {
        for (int y = -8 - size; y <= 10; ++y) {
          for (int x = -8 - size; x <= 10; ++x) {
            const Eigen::Vector3i v(x, y, z);
            ASSERT_EQ(pyramid.value(h, v), dense.min_over_cube(v, size))
                << "seed " << seed << " height " << h << " at " << x << " " << y << " " << z;
          }
        }
      }
    }
  }
}

TEST(MinAbsTsdfPyramid3d, TheBoundOfANodeIsNeverAboveAnyLeafBelowIt) {
  std::mt19937 rng(4);
  const TsdfGrid3d grid = random_grid(rng, -8, 8);
  const MinAbsTsdfPyramid3d pyramid(grid, 4);
  std::uniform_int_distribution<int> coordinate(-12, 10);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3i> scan;
    for (int i = 0; i < 40; ++i) scan.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
    const Eigen::Vector3i node(coordinate(rng) / 2, coordinate(rng) / 2, coordinate(rng) / 2);
    for (int h = 1; h < 4; ++h) {
      const double bound = pyramid.mean_value(h, scan, node);
      double best_leaf = std::numeric_limits<double>::infinity();
      const int size = 1 << h;
      for (int dz = 0; dz < size; ++dz) {
        for (int dy = 0; dy < size; ++dy) {
          for (int dx = 0; dx < size; ++dx) {
            best_leaf = std::min(best_leaf, pyramid.mean_value(0, scan, node + Eigen::Vector3i(dx, dy, dz)));
          }
        }
      }
      ASSERT_LE(bound, best_leaf) << "trial " << trial << " height " << h;
    }
  }
}

TEST(MinAbsTsdfPyramid3d, TheCutoffOnlyStopsSumsThatCannotPassIt) {
  std::mt19937 rng(5);
  const TsdfGrid3d grid = random_grid(rng, -6, 6);
  const MinAbsTsdfPyramid3d pyramid(grid, 3);
  std::uniform_int_distribution<int> coordinate(-8, 8);
  std::vector<Eigen::Vector3i> scan;
  for (int i = 0; i < 60; ++i) scan.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
  for (int h = 0; h < 3; ++h) {
    const double exact = pyramid.mean_value(h, scan, Eigen::Vector3i::Zero());
    double by_hand = 0.0;
    for (const Eigen::Vector3i& v : scan) by_hand += pyramid.value(h, v);
    EXPECT_NEAR(exact, by_hand / static_cast<double>(scan.size()), 1e-6);
    EXPECT_EQ(pyramid.mean_value_below(h, scan, Eigen::Vector3i::Zero(), exact + 1e-6), exact);
    EXPECT_EQ(pyramid.mean_value_below(h, scan, Eigen::Vector3i::Zero(), exact), exact);
    EXPECT_EQ(pyramid.mean_value_below(h, scan, Eigen::Vector3i::Zero(), exact * 0.9),
              std::numeric_limits<double>::infinity());
  }
  EXPECT_FLOAT_EQ(static_cast<float>(pyramid.mean_value(0, {}, Eigen::Vector3i::Zero())), static_cast<float>(kTau));
}

TEST(MinAbsTsdfPyramid3d, StoresOnlyBlocksNearSurfaces) {
  // A 40 m x 40 m floor of known free space with one small patch of surface: storage follows the patch.
  TsdfGrid3d grid({kResolution, kTau});
  for (int y = -200; y < 200; ++y) {
    for (int x = -200; x < 200; ++x) grid.voxel({x, y, 0}) = {static_cast<float>(kTau), 1.0F};
  }
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) grid.voxel({x, y, 0}) = {0.01F, 1.0F};
  }
  const MinAbsTsdfPyramid3d pyramid(grid, 5);
  EXPECT_EQ(pyramid.block_count(0), 1U);
  for (int h = 1; h < 5; ++h) EXPECT_LE(pyramid.block_count(h), 27U) << "height " << h;
  EXPECT_LT(pyramid.memory_bytes(), 200U * 1024U);
  EXPECT_LT(pyramid.memory_bytes(), grid.memory_bytes() / 20);
  EXPECT_FLOAT_EQ(pyramid.value(4, {-15, -15, -15}), pyramid.value(0, {0, 0, 0}));
  EXPECT_FLOAT_EQ(pyramid.value(4, {-16, 0, 0}), static_cast<float>(kTau));
}

TEST(MinAbsTsdfPyramid3d, HandlesAnEmptyGridAndRejectsBadHeights) {
  const TsdfGrid3d grid({kResolution, kTau});
  const MinAbsTsdfPyramid3d pyramid(grid, 3);
  EXPECT_TRUE(pyramid.empty());
  EXPECT_FLOAT_EQ(pyramid.value(2, {1, 2, 3}), static_cast<float>(kTau));
  const std::vector<Eigen::Vector3i> scan{{0, 0, 0}, {5, 5, 5}};
  EXPECT_NEAR(pyramid.mean_value(2, scan, Eigen::Vector3i::Zero()), kTau, 1e-6);
  EXPECT_THROW(MinAbsTsdfPyramid3d(grid, 0), std::invalid_argument);
  EXPECT_THROW(MinAbsTsdfPyramid3d(grid, 13), std::invalid_argument);
}

TEST(DiscretizeScan3d, FloorsThePlacedPoints) {
  const std::vector<Eigen::Vector3d> points{{0.05, 0.0, 0.0}, {-0.05, 0.26, 1.0}};
  const Rigid3d pose = Rigid3d::from_translation_rpy({1.0, 0.0, -0.02}, 0.0, 0.0, 0.0);
  const auto voxels = discretize_scan(points, pose, 0.1);
  ASSERT_EQ(voxels.size(), 2U);
  EXPECT_EQ(voxels[0], Eigen::Vector3i(10, 0, -1));
  EXPECT_EQ(voxels[1], Eigen::Vector3i(9, 2, 9));
}

}  // namespace
}  // namespace cairn::mapping
