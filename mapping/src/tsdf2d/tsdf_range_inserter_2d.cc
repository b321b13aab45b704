#include "cairn/mapping/tsdf2d/tsdf_range_inserter_2d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cairn::mapping {

double tsdf_update_weight(double d_m, double truncation_distance_m, const TsdfRangeInserter2dOptions& options) {
  if (d_m > truncation_distance_m) return options.free_space_weight;
  if (d_m >= -options.epsilon_m) return 1.0;
  const double behind = d_m + options.epsilon_m;
  return std::exp(-options.sigma_per_m2 * behind * behind);
}

TsdfRangeInserter2d::TsdfRangeInserter2d(const TsdfRangeInserter2dOptions& options) : options_(options) {
  if (!(options.epsilon_m >= 0.0) || !(options.sigma_per_m2 >= 0.0) || !(options.free_space_weight >= 0.0) ||
      !(options.max_free_space_m >= 0.0) || !(options.max_weight > 0.0)) {
    throw std::invalid_argument(
        "TsdfRangeInserter2d: epsilon_m, sigma_per_m2, free_space_weight, max_free_space_m must be >= 0 and "
        "max_weight > 0");
  }
}

void TsdfRangeInserter2d::insert(const LaserScan2d& scan, const Rigid2d& T_map_sensor, TsdfGrid2d& grid) const {
  const Eigen::Vector2d origin = T_map_sensor.translation();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.is_valid(i)) continue;
    insert_ray(origin, T_map_sensor * scan.point_in_sensor(i), grid);
  }
}

void TsdfRangeInserter2d::insert_points(std::span<const Eigen::Vector2d> points_in_sensor, const Rigid2d& T_map_sensor,
                                        TsdfGrid2d& grid) const {
  const Eigen::Vector2d origin = T_map_sensor.translation();
  const Eigen::Matrix2d R = T_map_sensor.rotation_matrix();  // once, not per point
  for (const Eigen::Vector2d& p : points_in_sensor) insert_ray(origin, R * p + origin, grid);
}

void TsdfRangeInserter2d::insert_ray(const Eigen::Vector2d& origin, const Eigen::Vector2d& end, TsdfGrid2d& grid) const {
  const double range = (end - origin).norm();
  if (!(range > 0.0) || !std::isfinite(range)) return;
  const double tau = grid.truncation_distance_m();
  const double r = grid.resolution_m();
  const Eigen::Vector2d dir = (end - origin) / range;
  // Traverse t in [t_begin, t_end] along origin + t * dir (Amanatides-Woo cell walk).
  const double t_begin = std::max(0.0, range - options_.max_free_space_m);
  const double t_end = range + tau;
  const Eigen::Vector2d start = origin + t_begin * dir;
  Eigen::Vector2i cell = grid.cell_index(start);
  int step[2];
  double t_max[2];
  double t_delta[2];
  for (int a = 0; a < 2; ++a) {
    if (dir[a] > 0.0) {
      step[a] = 1;
      t_max[a] = t_begin + ((cell[a] + 1) * r - start[a]) / dir[a];
      t_delta[a] = r / dir[a];
    } else if (dir[a] < 0.0) {
      step[a] = -1;
      t_max[a] = t_begin + (cell[a] * r - start[a]) / dir[a];
      t_delta[a] = -r / dir[a];
    } else {
      step[a] = 0;
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  const float max_weight = static_cast<float>(options_.max_weight);
  TsdfGrid2d::BlockCursor cursor;
  for (;;) {
    // eq. 5.7 with the cell centre projected on the ray; positive in front of the surface.
    const double d = range - (grid.cell_center(cell) - origin).dot(dir);
    if (d >= -tau && d <= options_.max_free_space_m) {
      const double phi = std::clamp(d, -tau, tau);                       // eq. 5.6
      const double w = tsdf_update_weight(d, tau, options_);             // eq. 5.10
      if (w > 0.0) {
        TsdfCell2d& c = grid.cell(cell, cursor);
        const double total = static_cast<double>(c.weight) + w;
        c.sdf_m = static_cast<float>((static_cast<double>(c.weight) * c.sdf_m + w * phi) / total);  // eq. 5.8
        c.weight = std::min(static_cast<float>(total), max_weight);                                 // eq. 5.9
      }
    }
    const int a = t_max[0] < t_max[1] ? 0 : 1;
    if (t_max[a] > t_end) break;
    cell[a] += step[a];
    t_max[a] += t_delta[a];
  }
}

}  // namespace cairn::mapping
