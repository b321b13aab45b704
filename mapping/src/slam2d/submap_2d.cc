#include "cairn/mapping/slam2d/submap_2d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cairn::mapping {
namespace {

TsdfGrid2dOptions grid_options(double resolution_m, double truncation_cells) {
  if (!(resolution_m > 0.0) || !(truncation_cells > 0.0)) {
    throw std::invalid_argument("Submap2d: resolutions and truncation_cells must be > 0");
  }
  TsdfGrid2dOptions o;
  o.resolution_m = resolution_m;
  o.truncation_distance_m = truncation_cells * resolution_m;
  return o;
}

// Cells an insertion may touch: around every end point (truncation band) and the sensor origin; the
// free-space part of each ray lies between them.
void extend_bounds(const TsdfGrid2d& grid, std::span<const Eigen::Vector2d> points_in_sensor,
                   const Rigid2d& T_submap_sensor, Eigen::AlignedBox2i& bounds) {
  const int margin = static_cast<int>(std::ceil(grid.truncation_distance_m() / grid.resolution_m())) + 1;
  bounds.extend(grid.cell_index(T_submap_sensor.translation()));
  const Eigen::Matrix2d R = T_submap_sensor.rotation_matrix();
  for (const Eigen::Vector2d& p : points_in_sensor) {
    const Eigen::Vector2i c = grid.cell_index(R * p + T_submap_sensor.translation());
    bounds.extend(Eigen::Vector2i(c.x() - margin, c.y() - margin));
    bounds.extend(Eigen::Vector2i(c.x() + margin, c.y() + margin));
  }
}

}  // namespace

Submap2d::Submap2d(const Rigid2d& T_local_submap, const Submap2dOptions& options)
    : T_local_submap_(T_local_submap),
      insertions_per_submap_(options.insertions_per_submap),
      inserter_(options.inserter),
      fine_(grid_options(options.fine_resolution_m, options.truncation_cells)),
      coarse_(grid_options(options.coarse_resolution_m, options.truncation_cells)) {
  if (options.insertions_per_submap == 0) throw std::invalid_argument("Submap2d: insertions_per_submap must be > 0");
}

bool Submap2d::insert(std::span<const Eigen::Vector2d> points_in_sensor, const Rigid2d& T_local_sensor) {
  if (finished()) return false;
  const Rigid2d T_submap_sensor = T_local_submap_.inverse() * T_local_sensor;
  inserter_.insert_points(points_in_sensor, T_submap_sensor, fine_);
  inserter_.insert_points(points_in_sensor, T_submap_sensor, coarse_);
  extend_bounds(fine_, points_in_sensor, T_submap_sensor, fine_bounds_);
  extend_bounds(coarse_, points_in_sensor, T_submap_sensor, coarse_bounds_);
  ++insertions_;
  return true;
}

}  // namespace cairn::mapping
