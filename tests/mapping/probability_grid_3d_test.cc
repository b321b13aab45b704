#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/probability3d/probability_differentiable_sample.h"
#include "cairn/mapping/probability3d/probability_grid_3d.h"
#include "cairn/mapping/probability3d/probability_range_inserter_3d.h"

namespace cairn::mapping {
namespace {

// Beams from the origin onto the wall x = 2.05 m (mid-voxel at 0.1 m), spread over a few degrees.
std::vector<Eigen::Vector3d> wall_hits() {
  std::vector<Eigen::Vector3d> ends;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) ends.emplace_back(2.05, 0.01 * i + 0.005, 0.01 * j + 0.005);
  }
  return ends;
}

TEST(ProbabilityGrid3d, HitsAndTheLastFreeVoxelsFollowCartographersUpdate) {
  ProbabilityGrid3d grid(0.1);
  const ProbabilityRangeInserter3d inserter;
  const std::vector<Eigen::Vector3d> origin{Eigen::Vector3d::Zero()};
  inserter.insert(wall_hits(), origin, 0, grid);
  EXPECT_FLOAT_EQ(grid.probability({20, 0, 0}), 0.55F);  // the wall: observed once, occupied
  EXPECT_FLOAT_EQ(grid.probability({19, 0, 0}), 0.49F);  // the two voxels in front: free
  EXPECT_FLOAT_EQ(grid.probability({18, 0, 0}), 0.49F);
  EXPECT_FLOAT_EQ(grid.probability({17, 0, 0}), 0.0F);   // farther: not updated (Cartographer's 2 voxels)
  EXPECT_FLOAT_EQ(grid.probability({21, 0, 0}), 0.0F);   // behind: unknown
  // The same insertion again changes nothing; a new one multiplies the odds.
  inserter.insert(wall_hits(), origin, 0, grid);
  EXPECT_FLOAT_EQ(grid.probability({20, 0, 0}), 0.55F);
  inserter.insert(wall_hits(), origin, 1, grid);
  const double odds = (0.55 / 0.45) * (0.55 / 0.45);
  EXPECT_NEAR(grid.probability({20, 0, 0}), odds / (1 + odds), 1e-6);
  for (std::uint32_t k = 2; k < 40; ++k) inserter.insert(wall_hits(), origin, k, grid);
  EXPECT_FLOAT_EQ(grid.probability({20, 0, 0}), ProbabilityGrid3d::kMaxProbability);  // clamped
  EXPECT_GT(grid.known_voxel_count(), 3U);
}

TEST(ProbabilityGrid3d, InterpolationGradientMatchesNumericDifferencesAndJetsCarryIt) {
  ProbabilityGrid3d grid(0.1);
  const ProbabilityRangeInserter3d inserter;
  const std::vector<Eigen::Vector3d> origin{Eigen::Vector3d::Zero()};
  for (std::uint32_t k = 0; k < 5; ++k) inserter.insert(wall_hits(), origin, k, grid);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(1.85, 2.2);
  std::uniform_real_distribution<double> yz(-0.08, 0.08);
  const double h = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Eigen::Vector3d p(x(rng), yz(rng), yz(rng));
    const ProbabilitySample3d s = grid.interpolate(p);
    EXPECT_GE(s.probability, ProbabilityGrid3d::kMinProbability - 1e-9);
    EXPECT_LE(s.probability, ProbabilityGrid3d::kMaxProbability + 1e-9);
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = h;
      const double numeric = (grid.interpolate(p + d).probability - grid.interpolate(p - d).probability) / (2 * h);
      EXPECT_NEAR(s.gradient[a], numeric, 1e-4) << "axis " << a << " at " << p.transpose();
    }
    EXPECT_DOUBLE_EQ(sample_probability(grid, p), s.probability);
  }
  // Unknown space reads as free: no pull.
  const ProbabilitySample3d far = grid.interpolate({10.0, 10.0, 10.0});
  EXPECT_FLOAT_EQ(static_cast<float>(far.probability), ProbabilityGrid3d::kMinProbability);
  EXPECT_EQ(far.gradient.norm(), 0.0);
}

TEST(ProbabilityRangeInserter3d, RejectsBadOptionsAndOrigins) {
  EXPECT_THROW(ProbabilityRangeInserter3d({0.45F, 0.49F, 2}), std::invalid_argument);
  EXPECT_THROW(ProbabilityRangeInserter3d({0.55F, 0.51F, 2}), std::invalid_argument);
  EXPECT_THROW(ProbabilityRangeInserter3d({0.55F, 0.49F, -1}), std::invalid_argument);
  EXPECT_THROW(ProbabilityGrid3d(0.0), std::invalid_argument);
  ProbabilityGrid3d grid(0.1);
  const ProbabilityRangeInserter3d inserter;
  const std::vector<Eigen::Vector3d> two_origins(2, Eigen::Vector3d::Zero());
  EXPECT_THROW(inserter.insert(wall_hits(), two_origins, 0, grid), std::invalid_argument);
  const std::vector<Eigen::Vector3d> nan_end{Eigen::Vector3d::Constant(std::nan(""))};
  inserter.insert(nan_end, {two_origins.data(), 1}, 0, grid);
  EXPECT_EQ(grid.block_count(), 0U);
}

}  // namespace
}  // namespace cairn::mapping
