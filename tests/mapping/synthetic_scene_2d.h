#pragma once
// Analytic 2D scenes for the constraint-search tests: walls as line segments, an ideal range finder
// cast against them, and a TSDF built from a few such scans.

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_range_inserter_2d.h"

namespace cairn::mapping::testing {

struct Wall {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

inline void add_box(std::vector<Wall>& walls, double x0, double y0, double x1, double y1) {
  walls.push_back({{x0, y0}, {x1, y0}});
  walls.push_back({{x1, y0}, {x1, y1}});
  walls.push_back({{x1, y1}, {x0, y1}});
  walls.push_back({{x0, y1}, {x0, y0}});
}

// 10 m x 7 m room with two pillars and a wall stub: no symmetry, every direction constrained.
inline std::vector<Wall> asymmetric_room() {
  std::vector<Wall> w;
  add_box(w, -5.0, -3.5, 5.0, 3.5);
  add_box(w, 1.2, -1.0, 2.0, 0.1);
  add_box(w, -3.2, 1.5, -2.6, 2.4);
  w.push_back({{-1.0, -3.5}, {-1.0, -1.8}});
  w.push_back({{3.0, 2.0}, {5.0, 2.0}});
  return w;
}

// A different room: a long corridor with alcoves, for rejection tests.
inline std::vector<Wall> corridor_with_alcoves() {
  std::vector<Wall> w;
  add_box(w, -6.0, -1.0, 6.0, 1.0);
  add_box(w, -4.0, 1.0, -3.0, 2.5);
  add_box(w, 2.5, -2.2, 3.3, -1.0);
  return w;
}

// Distance along unit direction d from o to the nearest wall, +inf if none.
inline double cast_ray(const std::vector<Wall>& walls, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    const Eigen::Vector2d e = w.b - w.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::fabs(den) < 1e-12) continue;
    const Eigen::Vector2d q = w.a - o;
    const double t = (q.x() * e.y() - q.y() * e.x()) / den;  // along the ray
    const double u = (q.x() * d.y() - q.y() * d.x()) / den;  // along the wall
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

// End points (sensor frame) of `beams` evenly spaced beams over the full circle, max range max_range_m.
inline std::vector<Eigen::Vector2d> simulate_scan(const std::vector<Wall>& walls, const Rigid2d& T_map_sensor,
                                                  int beams, double max_range_m = 20.0) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < beams; ++i) {
    const double a = -std::numbers::pi + 2.0 * std::numbers::pi * i / beams;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const double range = cast_ray(walls, T_map_sensor.translation(), T_map_sensor.rotation_matrix() * dir);
    if (range < max_range_m) points.push_back(range * dir);
  }
  return points;
}

// A TSDF of `walls` seen from `poses` (360 beams each).
inline TsdfGrid2d build_tsdf(const std::vector<Wall>& walls, const std::vector<Rigid2d>& poses,
                             const TsdfGrid2dOptions& grid_options) {
  TsdfGrid2d grid(grid_options);
  const TsdfRangeInserter2d inserter({});
  for (const Rigid2d& pose : poses) inserter.insert_points(simulate_scan(walls, pose, 360), pose, grid);
  return grid;
}

}  // namespace cairn::mapping::testing
