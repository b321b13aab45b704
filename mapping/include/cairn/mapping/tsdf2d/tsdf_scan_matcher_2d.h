#pragma once
// Scan-to-TSDF registration in 2D (thesis 5.5.3, eq. 5.12 without the odometry term, after Bylow et
// al.): find T_map_sensor minimising sum_k rho(Phi_I(T * p_k)^2), Phi_I the bilinear interpolation of
// the grid, solved with Levenberg-Marquardt in Ceres (analytic Jacobian from the interpolation
// gradient). A point whose interpolation is invalid (a neighbour unknown) contributes nothing at that
// iterate. The convergence basin is about the truncation distance; seed it with odometry.
// Thread-safe for concurrent calls on a grid nobody writes.

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

namespace cairn::mapping {

struct TsdfScanMatcher2dOptions {
  int max_iterations = 25;            // Levenberg-Marquardt iterations
  double huber_scale_m = 0.0;         // Huber loss scale on the distance residual; 0 = plain least squares
  double min_valid_fraction = 0.2;    // fewer points with a valid interpolation at the seed: Error
};

struct TsdfScanMatch2d {
  Rigid2d T_map_sensor;
  double initial_cost = 0.0;          // 0.5 * sum of squared residuals (Ceres' convention)
  double final_cost = 0.0;
  std::size_t valid_points_at_seed = 0;
  std::size_t valid_points_at_solution = 0;
  int iterations = 0;
  bool converged = false;             // Ceres reported convergence (not the iteration limit)
};

class TsdfScanMatcher2d {
 public:
  // Throws std::invalid_argument for max_iterations < 1, a negative Huber scale or a fraction outside [0, 1].
  explicit TsdfScanMatcher2d(const TsdfScanMatcher2dOptions& options);

  // points_in_sensor: beam end points in the sensor frame. Error if there are no points or too few
  // valid ones at the seed.
  Result<TsdfScanMatch2d> match(const TsdfGrid2d& grid, std::span<const Eigen::Vector2d> points_in_sensor,
                                const Rigid2d& initial_T_map_sensor) const;

 private:
  TsdfScanMatcher2dOptions options_;
};

}  // namespace cairn::mapping
