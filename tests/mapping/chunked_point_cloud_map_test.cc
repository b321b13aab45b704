#include "cairn/mapping/chunked_point_cloud_map.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

namespace cairn::mapping {
namespace {

// A 4 x 4 m wall patch 5 m ahead of the base, 0.1 m spacing.
PointCloud wall_in_base(const Rigid3d& T_world_base) {
  PointCloud c;
  const Rigid3d T_base_world = T_world_base.inverse();
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      const Eigen::Vector3d p_world(5.05, -2.0 + 0.1 * i + 0.05, 0.05 + 0.1 * j);
      c.push_back((T_base_world * p_world).cast<float>(), 0, 1.0F, 0);
    }
  }
  return c;
}

ChunkedPointCloudMapOptions options(std::size_t sweeps_per_chunk) {
  ChunkedPointCloudMapOptions o;
  o.voxels.voxel_size_m = 0.1;
  o.voxels.min_range_m = 0.1;
  o.voxels.max_range_m = 50.0;
  o.sweeps_per_chunk = sweeps_per_chunk;
  return o;
}

TEST(ChunkedPointCloudMap, RejectsZeroSweepsPerChunk) {
  EXPECT_THROW(ChunkedPointCloudMap(options(0)), std::invalid_argument);
}

TEST(ChunkedPointCloudMap, GroupsSweepsIntoChunksAnchoredAtTheirFirstSweep) {
  ChunkedPointCloudMap map(options(3));
  for (std::size_t k = 0; k < 7; ++k) {
    const Rigid3d T_world_base(Eigen::Vector3d(0.1 * static_cast<double>(k), 0, 0), Eigen::Quaterniond::Identity());
    map.insert(k, wall_in_base(T_world_base), T_world_base);
  }
  EXPECT_EQ(map.chunk_count(), 3U);  // sweeps 0-2, 3-5, 6 (open)
  std::vector<std::size_t> anchors;
  const VoxelPointCloudAccumulator all = map.assemble([&](std::size_t anchor) -> std::optional<Rigid3d> {
    anchors.push_back(anchor);
    return Rigid3d(Eigen::Vector3d(0.1 * static_cast<double>(anchor), 0, 0), Eigen::Quaterniond::Identity());
  });
  EXPECT_EQ(anchors, (std::vector<std::size_t>{0, 3, 6}));
  // Every chunk saw the same wall: the assembled map is the wall once, the open chunk included.
  EXPECT_EQ(all.size(), 1600U);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_NEAR(all.point(i).position_in_map.x(), 5.05F, 1e-4F);
}

TEST(ChunkedPointCloudMap, AssemblyFollowsCorrectedAnchorPoses) {
  // The odometry drifts 0.2 m in y per sweep; the corrected anchors put each chunk back.
  ChunkedPointCloudMap map(options(2));
  const auto truth = [](std::size_t k) {
    return Rigid3d(Eigen::Vector3d(0.3 * static_cast<double>(k), 0, 0), Eigen::Quaterniond::Identity());
  };
  const auto drifted = [&](std::size_t k) {
    return Rigid3d(Eigen::Vector3d(0, 0.2 * static_cast<double>(k), 0), Eigen::Quaterniond::Identity()) * truth(k);
  };
  for (std::size_t k = 0; k < 6; ++k) map.insert(k, wall_in_base(truth(k)), drifted(k));

  // Placed by the drifted poses the chunks disagree: the wall smears over y.
  const VoxelPointCloudAccumulator smeared =
      map.assemble([&](std::size_t a) -> std::optional<Rigid3d> { return drifted(a); });
  EXPECT_GT(smeared.size(), 1600U);
  // Within a chunk the drift is still there (relative odometry kept), but a chunk of one sweep pair
  // placed by the true anchor lands on the true wall up to that one-sweep drift.
  const VoxelPointCloudAccumulator corrected =
      map.assemble([&](std::size_t a) -> std::optional<Rigid3d> { return truth(a); });
  EXPECT_LT(corrected.size(), smeared.size());
  for (std::size_t i = 0; i < corrected.size(); ++i) {
    const Eigen::Vector3f p = corrected.point(i).position_in_map;
    EXPECT_NEAR(p.x(), 5.05F, 1e-4F);
    EXPECT_GE(p.y(), -2.0F - 0.01F);
    EXPECT_LE(p.y(), 2.0F + 0.2F + 0.01F);
  }
}

TEST(ChunkedPointCloudMap, LeavesOutChunksWithoutAPose) {
  ChunkedPointCloudMap map(options(1));
  const Rigid3d identity;
  map.insert(0, wall_in_base(identity), identity);
  map.insert(1, wall_in_base(identity), identity);
  const VoxelPointCloudAccumulator none = map.assemble([](std::size_t) { return std::optional<Rigid3d>(); });
  EXPECT_EQ(none.size(), 0U);
  EXPECT_EQ(map.point_count(), 3200U);
  EXPECT_GT(map.memory_bytes(), 0U);
}

}  // namespace
}  // namespace cairn::mapping
