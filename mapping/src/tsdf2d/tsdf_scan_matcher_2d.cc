#include "cairn/mapping/tsdf2d/tsdf_scan_matcher_2d.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>

namespace cairn::mapping {
namespace {

// cos and sin of the last heading asked for: every residual of one problem reads the same pose, so
// one evaluation of all of them needs them once, not once per point. Shared by the residuals of one
// match() call, which Ceres evaluates on one thread (num_threads = 1 below).
struct HeadingTrig {
  double theta = std::numeric_limits<double>::quiet_NaN();
  double c = 1.0;
  double s = 0.0;
  void at(double t) {
    if (t == theta) return;
    theta = t;
    c = std::cos(t);
    s = std::sin(t);
  }
};

// Residual Phi_I(R(theta) p + t) for one point; parameters (x, y, theta).
class TsdfPointResidual final : public ceres::SizedCostFunction<1, 3> {
 public:
  TsdfPointResidual(const TsdfGrid2d& grid, const Eigen::Vector2d& point, HeadingTrig& trig)
      : grid_(grid), point_(point), trig_(trig) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* pose = parameters[0];
    trig_.at(pose[2]);
    const double c = trig_.c;
    const double s = trig_.s;
    const Eigen::Vector2d q(c * point_.x() - s * point_.y() + pose[0], s * point_.x() + c * point_.y() + pose[1]);
    const auto sample = grid_.interpolate(q);
    if (!sample) {
      residuals[0] = 0.0;
      if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][0] = jacobians[0][1] = jacobians[0][2] = 0.0;
      return true;
    }
    residuals[0] = sample->sdf_m;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      const Eigen::Vector2d dq_dtheta(-s * point_.x() - c * point_.y(), c * point_.x() - s * point_.y());
      jacobians[0][0] = sample->gradient.x();
      jacobians[0][1] = sample->gradient.y();
      jacobians[0][2] = sample->gradient.dot(dq_dtheta);
    }
    return true;
  }

 private:
  const TsdfGrid2d& grid_;
  Eigen::Vector2d point_;
  HeadingTrig& trig_;
};

std::size_t count_valid(const TsdfGrid2d& grid, std::span<const Eigen::Vector2d> points, const Rigid2d& T) {
  std::size_t n = 0;
  for (const Eigen::Vector2d& p : points) n += grid.interpolate(T * p).has_value() ? 1 : 0;
  return n;
}

}  // namespace

TsdfScanMatcher2d::TsdfScanMatcher2d(const TsdfScanMatcher2dOptions& options) : options_(options) {
  if (options.max_iterations < 1 || !(options.huber_scale_m >= 0.0) || !(options.min_valid_fraction >= 0.0) ||
      options.min_valid_fraction > 1.0) {
    throw std::invalid_argument(
        "TsdfScanMatcher2d: need max_iterations >= 1, huber_scale_m >= 0, 0 <= min_valid_fraction <= 1");
  }
}

Result<TsdfScanMatch2d> TsdfScanMatcher2d::match(const TsdfGrid2d& grid, std::span<const Eigen::Vector2d> points,
                                                 const Rigid2d& initial_T_map_sensor) const {
  if (points.empty()) return Error{"scan matching: no points"};
  TsdfScanMatch2d out;
  out.valid_points_at_seed = count_valid(grid, points, initial_T_map_sensor);
  if (static_cast<double>(out.valid_points_at_seed) <
      options_.min_valid_fraction * static_cast<double>(points.size()) || out.valid_points_at_seed == 0) {
    return Error{"scan matching: only " + std::to_string(out.valid_points_at_seed) + " of " +
                 std::to_string(points.size()) + " points fall on known map cells at the seed"};
  }
  double pose[3] = {initial_T_map_sensor.translation().x(), initial_T_map_sensor.translation().y(),
                    initial_T_map_sensor.angle_rad()};
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  // One loss shared by every residual (stateless; not one heap object per point).
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::HuberLoss huber(options_.huber_scale_m > 0.0 ? options_.huber_scale_m : 1.0);
  ceres::LossFunction* loss = options_.huber_scale_m > 0.0 ? &huber : nullptr;
  ceres::Problem problem(problem_options);
  HeadingTrig trig;
  for (const Eigen::Vector2d& p : points) problem.AddResidualBlock(new TsdfPointResidual(grid, p, trig), loss, pose);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  out.T_map_sensor = Rigid2d({pose[0], pose[1]}, pose[2]);
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.valid_points_at_solution = count_valid(grid, points, out.T_map_sensor);
  return out;
}

}  // namespace cairn::mapping
