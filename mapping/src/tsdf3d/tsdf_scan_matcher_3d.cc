#include "cairn/mapping/tsdf3d/tsdf_scan_matcher_3d.h"

#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include "cairn/mapping/tsdf3d/tsdf_differentiable_sample.h"

namespace cairn::mapping {
namespace {

// Phi(R p + t); parameters: translation (3), quaternion (x, y, z, w).
struct TsdfPointCost {
  TsdfPointCost(const MultiResolutionTsdf3d& map, const Eigen::Vector3d& point) : map_(map), point_(point) {}

  template <typename T>
  bool operator()(const T* translation, const T* rotation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Matrix<T, 3, 1> p = q * point_.cast<T>() + t;
    if (!sample_tsdf(map_, p, residual[0])) residual[0] = T(0.0);  // no valid level: no contribution
    return true;
  }

  const MultiResolutionTsdf3d& map_;
  Eigen::Vector3d point_;
};

struct ValidCounts {
  std::size_t valid = 0;
  std::size_t finest = 0;
};

ValidCounts count_valid(const MultiResolutionTsdf3d& map, std::span<const Eigen::Vector3d> points, const Rigid3d& T) {
  ValidCounts counts;
  for (const Eigen::Vector3d& p : points) {
    if (const auto s = map.interpolate(T * p)) {
      ++counts.valid;
      counts.finest += s->level == 0 ? 1 : 0;
    }
  }
  return counts;
}

}  // namespace

TsdfScanMatcher3d::TsdfScanMatcher3d(const TsdfScanMatcher3dOptions& options) : options_(options) {
  if (options.max_iterations < 1 || !(options.huber_scale_m >= 0.0) || !(options.min_valid_fraction >= 0.0) ||
      options.min_valid_fraction > 1.0 || options.num_threads < 1) {
    throw std::invalid_argument(
        "TsdfScanMatcher3d: need max_iterations >= 1, huber_scale_m >= 0, 0 <= min_valid_fraction <= 1, "
        "num_threads >= 1");
  }
}

Result<TsdfScanMatch3d> TsdfScanMatcher3d::match(const MultiResolutionTsdf3d& map, std::span<const Eigen::Vector3d> points,
                                                 const Rigid3d& initial_T_map_sensor) const {
  if (points.empty()) return Error{"scan matching: no points"};
  TsdfScanMatch3d out;
  out.valid_points_at_seed = count_valid(map, points, initial_T_map_sensor).valid;
  if (out.valid_points_at_seed == 0 ||
      static_cast<double>(out.valid_points_at_seed) < options_.min_valid_fraction * static_cast<double>(points.size())) {
    return Error{"scan matching: only " + std::to_string(out.valid_points_at_seed) + " of " +
                 std::to_string(points.size()) + " points fall on known map voxels at the seed"};
  }
  double translation[3] = {initial_T_map_sensor.translation().x(), initial_T_map_sensor.translation().y(),
                           initial_T_map_sensor.translation().z()};
  const Eigen::Quaterniond q0 = initial_T_map_sensor.rotation().normalized();
  double rotation[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (const Eigen::Vector3d& p : points) {
    ceres::LossFunction* loss = options_.huber_scale_m > 0.0 ? new ceres::HuberLoss(options_.huber_scale_m) : nullptr;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TsdfPointCost, 1, 3, 4>(new TsdfPointCost(map, p)), loss,
                             translation, rotation);
  }
  problem.SetManifold(rotation, new ceres::EigenQuaternionManifold);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.num_threads = options_.num_threads;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  out.T_map_sensor = Rigid3d(Eigen::Vector3d(translation[0], translation[1], translation[2]),
                             Eigen::Quaterniond(rotation[3], rotation[0], rotation[1], rotation[2]).normalized());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  const ValidCounts at_solution = count_valid(map, points, out.T_map_sensor);
  out.valid_points_at_solution = at_solution.valid;
  out.finest_level_points_at_solution = at_solution.finest;
  return out;
}

}  // namespace cairn::mapping
