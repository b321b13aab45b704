#include <thread>

#include <gtest/gtest.h>

#include "cairn/mapping/chunked_point_cloud_map.h"

namespace cairn::mapping {
namespace {

// A 2 x 2 m wall patch at x = 5 m, y from y0, 0.1 m spacing, seen from a base at (x_base, 0, 0).
PointCloud wall_in_base(double x_base, double y0) {
  PointCloud c;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      c.push_back(Eigen::Vector3f(static_cast<float>(5.05 - x_base), static_cast<float>(y0 + 0.1 * i + 0.05),
                                  static_cast<float>(0.05 + 0.1 * j)),
                  0, 1.0F, 0);
    }
  }
  return c;
}

Rigid3d at_x(double x) { return Rigid3d(Eigen::Vector3d(x, 0, 0), Eigen::Quaterniond::Identity()); }

ChunkedPointCloudMapOptions options() {
  ChunkedPointCloudMapOptions o;
  o.voxels.voxel_size_m = 0.1;
  o.voxels.min_range_m = 0.0;
  o.sweeps_per_chunk = 2;
  return o;
}

// Anchor a's pose shifted by 1 m in y: a correction the assembled map must show.
std::optional<Rigid3d> shifted(std::size_t a) {
  return Rigid3d(Eigen::Vector3d(0, 1.0, 0), Eigen::Quaterniond::Identity()) * at_x(0.5 * static_cast<double>(a));
}

void expect_same_points(const VoxelPointCloudAccumulator& a, const VoxelPointCloudAccumulator& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.point(i).position_in_map, b.point(i).position_in_map) << i;
}

TEST(ChunkedPointCloudMapSnapshot, AssemblesTheChunksOfItsTimeWhileTheMapGrows) {
  ChunkedPointCloudMap map(options());
  for (std::size_t k = 0; k < 5; ++k) map.insert(k, wall_in_base(0.5 * static_cast<double>(k), 2.0 * k), at_x(0.5 * k));
  // Sweeps 0-1, 2-3 sealed, 4 in the open chunk.
  const VoxelPointCloudAccumulator then = map.assemble(shifted);
  const ChunkedPointCloudMap::Snapshot snapshot = map.snapshot();
  EXPECT_EQ(snapshot.chunk_count(), 3U);

  // The map keeps growing on this thread (the open chunk gets a sweep, new chunks start) while the
  // snapshot is assembled on another.
  std::optional<VoxelPointCloudAccumulator> from_snapshot;
  std::thread worker([&] { from_snapshot.emplace(snapshot.assemble(shifted)); });
  for (std::size_t k = 5; k < 12; ++k) map.insert(k, wall_in_base(0.5 * static_cast<double>(k), 2.0 * k), at_x(0.5 * k));
  worker.join();

  ASSERT_TRUE(from_snapshot.has_value());
  expect_same_points(*from_snapshot, then);
  EXPECT_EQ(then.size(), 5U * 400U);
  EXPECT_GT(map.assemble(shifted).size(), then.size());  // the map itself did grow
  for (std::size_t i = 0; i < then.size(); ++i) EXPECT_GE(then.point(i).position_in_map.y(), 1.0F);  // shifted
}

TEST(ChunkedPointCloudMapSnapshot, AReservedAssemblyEqualsAnUnreservedOne) {
  ChunkedPointCloudMap map(options());
  for (std::size_t k = 0; k < 7; ++k) map.insert(k, wall_in_base(0.5 * static_cast<double>(k), 1.0 * k), at_x(0.5 * k));
  const VoxelPointCloudAccumulator plain = map.assemble(shifted);
  expect_same_points(map.assemble(shifted, 100000), plain);
  expect_same_points(map.snapshot().assemble(shifted, 100000), plain);
}

}  // namespace
}  // namespace cairn::mapping
