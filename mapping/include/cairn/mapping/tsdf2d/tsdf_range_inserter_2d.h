#pragma once
// Projective range-data update of a 2D TSDF (thesis 5.5.2, eqs. 5.7-5.10). For every valid beam with
// end point h seen from the sensor origin o, every cell c crossed by the ray from o to h + tau * dir
// receives the projective signed distance
//     d = |h - o| - (c_centre - o) . dir          (positive between sensor and surface)
// truncated to [-tau, tau] (eq. 5.6), merged by the weighted mean of eqs. 5.8-5.9 with the weight
// of eq. 5.10 written for this sign convention (d > 0 in front of the surface):
//     w(d) = w_free                       if d > tau          (free space in front of the band)
//            1                            if -eps <= d <= tau
//            exp(-sigma (d + eps)^2)      if d < -eps         (behind the surface)
// Cells further in front of the surface than max_free_space_m are not touched (saves time on long
// rays). Beams outside the scan's valid range are skipped entirely (no free-space carving).

#include <span>

#include <Eigen/Core>

#include "cairn/core/laser_scan_2d.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

namespace cairn::mapping {

struct TsdfRangeInserter2dOptions {
  double epsilon_m = 0.05;             // eps of eq. 5.10: band behind the surface with full weight
  double sigma_per_m2 = 100.0;         // sigma of eq. 5.10: weight decay behind the surface
  double free_space_weight = 0.3;      // w_free of eq. 5.10 (thesis: 0.1 .. 0.5 worked in 2D)
  double max_free_space_m = 1e9;       // only cells with d <= this are updated
  double max_weight = 1e4;             // accumulated weight is capped here (lets a map keep adapting)
};

// Eq. 5.10 for signed distance d (positive in front of the surface), truncation tau.
double tsdf_update_weight(double d_m, double truncation_distance_m, const TsdfRangeInserter2dOptions& options);

class TsdfRangeInserter2d {
 public:
  // Throws std::invalid_argument for negative epsilon, sigma, weights or max_free_space_m.
  explicit TsdfRangeInserter2d(const TsdfRangeInserter2dOptions& options);

  // Inserts every valid beam of `scan` taken at T_map_sensor.
  void insert(const LaserScan2d& scan, const Rigid2d& T_map_sensor, TsdfGrid2d& grid) const;
  // Inserts beam end points given in the sensor frame (sensor origin = ray origin).
  void insert_points(std::span<const Eigen::Vector2d> points_in_sensor, const Rigid2d& T_map_sensor,
                     TsdfGrid2d& grid) const;

 private:
  void insert_ray(const Eigen::Vector2d& origin, const Eigen::Vector2d& end, TsdfGrid2d& grid) const;
  TsdfRangeInserter2dOptions options_;
};

}  // namespace cairn::mapping
