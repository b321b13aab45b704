#pragma once
// A 2D occupancy grid cut out of the 3D voxel map (the map a ground station shows as nav_msgs/
// OccupancyGrid, and the slice image `cairn map` writes). Heights are map-frame z, whose origin is the
// robot base where the odometry started, so the bands are "relative to where the robot started":
//   occupied (100): a cell holding at least `min_obstacle_points` map voxels with
//                   obstacle_min_height_m <= z <= obstacle_max_height_m;
//   free (0):       no such voxel, but a voxel at floor level (floor_min_height_m <= z <
//                   obstacle_min_height_m), i.e. the lidar saw the ground there;
//   unknown (-1):   neither.
// This is a slice, not ray-traced free space: a ramp or step higher than obstacle_min_height_m above the
// start reads as occupied, which is also what a wheeled planner should assume there.
//
// The grid covers the bounding box of the voxels in those bands, padded by one cell, capped at
// max_cells_per_side (the cells nearest the origin are kept). Row-major, row 0 at origin_m.y(), column
// 0 at origin_m.x() (the nav_msgs convention). O(voxels); allocates the cell array.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::mapping {

struct OccupancySliceOptions {
  double resolution_m = 0.05;           // cell edge; > 0
  double floor_min_height_m = -1.0;     // lowest z counted as seen ground
  double obstacle_min_height_m = 0.1;   // band of obstacles (> floor_min_height_m)
  double obstacle_max_height_m = 1.5;   // (>= obstacle_min_height_m)
  std::uint32_t min_obstacle_points = 1;
  std::uint32_t max_cells_per_side = 4000;  // 200 m at 5 cm
};

struct OccupancySlice {
  static constexpr std::int8_t kUnknown = -1;
  static constexpr std::int8_t kFree = 0;
  static constexpr std::int8_t kOccupied = 100;
  // A received cell (0..100 probability) at or above this counts as occupied, as map_server's 0.65.
  static constexpr std::int8_t kOccupiedThreshold = 65;

  double resolution_m = 0.05;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // map-frame corner of cell (0, 0)
  std::uint32_t width = 0;                             // columns (x)
  std::uint32_t height = 0;                            // rows (y)
  std::vector<std::int8_t> cells;                      // width * height, row-major
  std::uint64_t occupied_cells = 0;
  std::uint64_t free_cells = 0;

  std::int8_t at(std::uint32_t column, std::uint32_t row) const { return cells[std::size_t{row} * width + column]; }
};

// Throws std::invalid_argument naming the field for invalid options. An empty map gives an empty grid.
OccupancySlice make_occupancy_slice(const VoxelPointCloudAccumulator& map, const OccupancySliceOptions& options);

}  // namespace cairn::mapping
