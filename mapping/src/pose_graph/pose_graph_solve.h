#pragma once
// Ceres plumbing shared by PoseGraph2d and PoseGraph3d (thesis 5.6.1): checks of options, node ids
// and information matrices, the choice of robust loss per constraint, and the Levenberg-Marquardt
// solve itself. Each graph keeps only its parameterisation and residual.

#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <ceres/problem.h>

namespace cairn::mapping::detail {

// Throws std::invalid_argument (message prefixed with `graph_name`) unless `information` is finite,
// symmetric and positive definite; returns the upper Cholesky factor U with U^T U = information.
template <int N>
Eigen::Matrix<double, N, N> upper_cholesky_factor(const Eigen::Matrix<double, N, N>& information,
                                                  const char* graph_name) {
  if (!information.allFinite() || !information.isApprox(information.transpose(), 1e-9)) {
    throw std::invalid_argument(std::string(graph_name) + ": constraint information must be finite and symmetric");
  }
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(information);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument(std::string(graph_name) + ": constraint information must be positive definite");
  }
  return llt.matrixU();
}

// Throws std::invalid_argument for a negative Huber scale, max_iterations < 1 or num_threads < 1.
void check_pose_graph_options(double huber_scale, int max_iterations, int num_threads, const char* graph_name);
// Throws std::out_of_range if node >= node_count; `where` names the caller in the message.
void check_node_id(std::size_t node, std::size_t node_count, const std::string& where);
// Throws like check_node_id for either end, std::invalid_argument if both ends are the same node.
void check_constraint_ends(std::size_t from_node, std::size_t to_node, std::size_t node_count, const std::string& where);

// Huber on loop closures, and on local constraints only when asked; nullptr means plain least
// squares. The caller hands the loss to a Problem that takes ownership.
ceres::LossFunction* make_constraint_loss(double huber_scale, bool is_loop_closure, bool robust_local_constraints);
// Problem options under which the Problem owns cost, loss and manifold objects.
ceres::Problem::Options owning_problem_options();

struct LevenbergMarquardtOutcome {
  double initial_cost = 0.0;  // Ceres' convention: 1/2 sum rho(...)
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;  // Ceres reported convergence (not the iteration limit)
  bool usable = false;     // Ceres deems the solution usable and the final cost is finite
  std::string message;     // Ceres' own account of how the solve ended
};
// Sparse normal Cholesky (dense QR when Ceres has no sparse backend), silent.
LevenbergMarquardtOutcome solve_levenberg_marquardt(ceres::Problem& problem, int max_iterations, int num_threads);

// Copies the outcome into a graph's summary type (PoseGraphSolveSummary2d / 3d) with the wall time
// since `start`.
template <typename Summary>
Summary to_solve_summary(const LevenbergMarquardtOutcome& outcome, std::chrono::steady_clock::time_point start) {
  Summary out;
  out.initial_cost = outcome.initial_cost;
  out.final_cost = outcome.final_cost;
  out.iterations = outcome.iterations;
  out.converged = outcome.converged;
  out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace cairn::mapping::detail
