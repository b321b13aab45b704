#pragma once
// Scan-to-TSDF registration in 3D (thesis 5.5.3, eq. 5.12 with one pose and without the odometry
// term): find T_map_sensor minimising sum_k rho(Phi(T * p_k)^2), where Phi is evaluated on the finest
// level of the multi-resolution map that is valid (and not saturated) at the point. Solved with
// Levenberg-Marquardt in Ceres, automatic differentiation through the interpolation, rotation as a
// unit quaternion on its manifold. A point without a valid level contributes nothing at that iterate.
// The convergence basin is about the coarsest level's truncation distance; seed it with odometry.
// Thread-safe for concurrent calls on a map nobody writes.

#include <span>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"

namespace cairn::mapping {

struct TsdfScanMatcher3dOptions {
  int max_iterations = 30;           // Levenberg-Marquardt iterations
  double huber_scale_m = 0.0;        // Huber loss on the distance residual; 0 = plain least squares
  double min_valid_fraction = 0.2;   // fewer points valid at the seed: Error
  int num_threads = 1;
};

struct TsdfScanMatch3d {
  Rigid3d T_map_sensor;
  double initial_cost = 0.0;         // 0.5 * sum of squared residuals (Ceres' convention)
  double final_cost = 0.0;
  std::size_t valid_points_at_seed = 0;
  std::size_t valid_points_at_solution = 0;
  std::size_t finest_level_points_at_solution = 0;  // evaluated on level 0
  int iterations = 0;
  bool converged = false;
};

class TsdfScanMatcher3d {
 public:
  // Throws std::invalid_argument for max_iterations < 1, negative Huber scale, fraction outside
  // [0, 1] or num_threads < 1.
  explicit TsdfScanMatcher3d(const TsdfScanMatcher3dOptions& options);

  Result<TsdfScanMatch3d> match(const MultiResolutionTsdf3d& map, std::span<const Eigen::Vector3d> points_in_sensor,
                                const Rigid3d& initial_T_map_sensor) const;

 private:
  TsdfScanMatcher3dOptions options_;
};

}  // namespace cairn::mapping
