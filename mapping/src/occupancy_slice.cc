#include "cairn/mapping/occupancy_slice.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cairn::mapping {
namespace {

void check(const OccupancySliceOptions& o) {
  if (!(o.resolution_m > 0.0)) throw std::invalid_argument("occupancy slice: resolution_m must be > 0");
  if (!(o.obstacle_min_height_m > o.floor_min_height_m)) {
    throw std::invalid_argument("occupancy slice: obstacle_min_height_m must be above floor_min_height_m");
  }
  if (!(o.obstacle_max_height_m >= o.obstacle_min_height_m)) {
    throw std::invalid_argument("occupancy slice: obstacle_max_height_m must be >= obstacle_min_height_m");
  }
  if (o.max_cells_per_side == 0) throw std::invalid_argument("occupancy slice: max_cells_per_side must be >= 1");
}

}  // namespace

OccupancySlice make_occupancy_slice(const VoxelPointCloudAccumulator& map, const OccupancySliceOptions& options) {
  check(options);
  OccupancySlice slice;
  slice.resolution_m = options.resolution_m;
  const auto in_bands = [&options](float z) {
    return z >= options.floor_min_height_m && z <= options.obstacle_max_height_m;
  };
  // Bounding box of the voxels in the bands, in cells.
  std::int64_t min_x = std::numeric_limits<std::int64_t>::max(), min_y = min_x;
  std::int64_t max_x = std::numeric_limits<std::int64_t>::min(), max_y = max_x;
  const double inv = 1.0 / options.resolution_m;
  const auto cell_of = [inv](float v) { return static_cast<std::int64_t>(std::floor(static_cast<double>(v) * inv)); };
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f p = map.point(i).position_in_map;
    if (!in_bands(p.z())) continue;
    min_x = std::min(min_x, cell_of(p.x()));
    max_x = std::max(max_x, cell_of(p.x()));
    min_y = std::min(min_y, cell_of(p.y()));
    max_y = std::max(max_y, cell_of(p.y()));
  }
  if (min_x > max_x) return slice;
  --min_x;
  --min_y;
  ++max_x;
  ++max_y;
  // Too large: keep the cells nearest the origin (where the robot started).
  const auto clamp_side = [&options](std::int64_t& lo, std::int64_t& hi) {
    const auto cap = static_cast<std::int64_t>(options.max_cells_per_side);
    if (hi - lo + 1 <= cap) return;
    lo = std::clamp<std::int64_t>(-cap / 2, lo, hi - cap + 1);
    hi = lo + cap - 1;
  };
  clamp_side(min_x, max_x);
  clamp_side(min_y, max_y);
  slice.width = static_cast<std::uint32_t>(max_x - min_x + 1);
  slice.height = static_cast<std::uint32_t>(max_y - min_y + 1);
  slice.origin_m = Eigen::Vector2d(static_cast<double>(min_x) * options.resolution_m,
                                   static_cast<double>(min_y) * options.resolution_m);
  std::vector<std::uint32_t> obstacles(std::size_t{slice.width} * slice.height, 0);
  std::vector<bool> floor(obstacles.size(), false);
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f p = map.point(i).position_in_map;
    if (!in_bands(p.z())) continue;
    const std::int64_t x = cell_of(p.x()) - min_x;
    const std::int64_t y = cell_of(p.y()) - min_y;
    if (x < 0 || y < 0 || x >= slice.width || y >= slice.height) continue;
    const std::size_t c = static_cast<std::size_t>(y) * slice.width + static_cast<std::size_t>(x);
    if (p.z() >= options.obstacle_min_height_m) {
      ++obstacles[c];
    } else {
      floor[c] = true;
    }
  }
  slice.cells.assign(obstacles.size(), OccupancySlice::kUnknown);
  for (std::size_t c = 0; c < obstacles.size(); ++c) {
    if (obstacles[c] >= options.min_obstacle_points) {
      slice.cells[c] = OccupancySlice::kOccupied;
      ++slice.occupied_cells;
    } else if (floor[c]) {
      slice.cells[c] = OccupancySlice::kFree;
      ++slice.free_cells;
    }
  }
  return slice;
}

}  // namespace cairn::mapping
