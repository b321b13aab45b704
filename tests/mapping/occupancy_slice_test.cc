#include "cairn/mapping/occupancy_slice.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "cairn/core/point_cloud.h"

namespace cairn::mapping {
namespace {

VoxelAccumulatorOptions map_options() {
  VoxelAccumulatorOptions o;
  o.voxel_size_m = 0.05;
  o.min_range_m = 0.0;
  o.max_range_m = 1e9;
  return o;
}

// A 2 m x 2 m floor at z = -0.1 (x, y in [0, 2)), a wall along x = 1.5 from y = 0 to 1 up to z = 1,
// and a ceiling at z = 2.5 over everything.
VoxelPointCloudAccumulator room() {
  VoxelPointCloudAccumulator map(map_options());
  PointCloud cloud;
  for (double x = 0.025; x < 2.0; x += 0.05) {
    for (double y = 0.025; y < 2.0; y += 0.05) {
      cloud.push_back(Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), -0.1F), 0, 0.0F, 0);
      cloud.push_back(Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 2.5F), 0, 0.0F, 0);
    }
  }
  for (double y = 0.025; y < 1.0; y += 0.05) {
    for (double z = 0.025; z < 1.0; z += 0.05) {
      cloud.push_back(Eigen::Vector3f(1.525F, static_cast<float>(y), static_cast<float>(z)), 0, 0.0F, 0);
    }
  }
  map.insert(cloud, Rigid3d());
  return map;
}

std::int8_t cell_at(const OccupancySlice& s, double x, double y) {
  const auto column = static_cast<std::uint32_t>((x - s.origin_m.x()) / s.resolution_m);
  const auto row = static_cast<std::uint32_t>((y - s.origin_m.y()) / s.resolution_m);
  return s.at(column, row);
}

TEST(OccupancySlice, WallIsOccupiedSeenFloorIsFreeAndTheRestUnknown) {
  const OccupancySlice s = make_occupancy_slice(room(), OccupancySliceOptions{});
  // The floor's 40 x 40 cells plus one cell of padding each side; the ceiling is above the band.
  EXPECT_EQ(s.width, 42U);
  EXPECT_EQ(s.height, 42U);
  EXPECT_NEAR(s.origin_m.x(), -0.05, 1e-9);
  EXPECT_NEAR(s.origin_m.y(), -0.05, 1e-9);
  EXPECT_EQ(s.cells.size(), 42U * 42U);
  EXPECT_EQ(cell_at(s, 1.525, 0.5), OccupancySlice::kOccupied);
  EXPECT_EQ(cell_at(s, 1.525, 1.5), OccupancySlice::kFree);  // beyond the wall's end
  EXPECT_EQ(cell_at(s, 0.5, 0.5), OccupancySlice::kFree);
  EXPECT_EQ(cell_at(s, -0.025, 0.5), OccupancySlice::kUnknown);  // padding
  EXPECT_EQ(s.occupied_cells, 20U);
  EXPECT_EQ(s.free_cells, 40U * 40U - 20U);
}

TEST(OccupancySlice, ObstacleBandAndMinimumPointsDecideOccupancy) {
  OccupancySliceOptions o;
  o.obstacle_min_height_m = 0.5;  // the wall's lower half now counts as seen ground
  o.min_obstacle_points = 10;     // the wall has 10 voxels per cell above 0.5 m
  const OccupancySlice s = make_occupancy_slice(room(), o);
  EXPECT_EQ(cell_at(s, 1.525, 0.5), OccupancySlice::kOccupied);
  o.min_obstacle_points = 11;
  EXPECT_EQ(cell_at(make_occupancy_slice(room(), o), 1.525, 0.5), OccupancySlice::kFree);
  o.obstacle_max_height_m = 3.0;  // the ceiling joins the band: everything occupied
  o.min_obstacle_points = 1;
  const OccupancySlice all = make_occupancy_slice(room(), o);
  EXPECT_EQ(all.occupied_cells, 40U * 40U);
  EXPECT_EQ(all.free_cells, 0U);
}

TEST(OccupancySlice, LargeMapsKeepTheCellsNearTheOrigin) {
  OccupancySliceOptions o;
  o.max_cells_per_side = 10;
  const OccupancySlice s = make_occupancy_slice(room(), o);
  EXPECT_EQ(s.width, 10U);
  EXPECT_EQ(s.height, 10U);
  EXPECT_LE(s.origin_m.x(), 0.0);  // the origin cell is inside
  EXPECT_GT(s.origin_m.x() + 10 * s.resolution_m, 0.0);
}

TEST(OccupancySlice, EmptyMapGivesAnEmptyGridAndBadOptionsThrow) {
  const VoxelPointCloudAccumulator empty(map_options());
  const OccupancySlice s = make_occupancy_slice(empty, OccupancySliceOptions{});
  EXPECT_EQ(s.width, 0U);
  EXPECT_TRUE(s.cells.empty());
  OccupancySliceOptions o;
  o.resolution_m = 0.0;
  EXPECT_THROW(make_occupancy_slice(empty, o), std::invalid_argument);
  o = OccupancySliceOptions{};
  o.obstacle_min_height_m = o.floor_min_height_m;
  EXPECT_THROW(make_occupancy_slice(empty, o), std::invalid_argument);
  o = OccupancySliceOptions{};
  o.obstacle_max_height_m = o.obstacle_min_height_m - 0.1;
  EXPECT_THROW(make_occupancy_slice(empty, o), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
