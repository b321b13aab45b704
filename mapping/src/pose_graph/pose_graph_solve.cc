#include "pose_graph_solve.h"

#include <cmath>

#include <ceres/loss_function.h>
#include <ceres/solver.h>

namespace cairn::mapping::detail {

void check_pose_graph_options(double huber_scale, int max_iterations, int num_threads, const char* graph_name) {
  if (!(huber_scale >= 0.0) || max_iterations < 1 || num_threads < 1) {
    throw std::invalid_argument(std::string(graph_name) +
                                ": need huber_scale >= 0, max_iterations >= 1, num_threads >= 1");
  }
}

void check_node_id(std::size_t node, std::size_t node_count, const std::string& where) {
  if (node >= node_count) {
    throw std::out_of_range(where + ": node " + std::to_string(node) + " does not exist (" +
                            std::to_string(node_count) + " nodes)");
  }
}

void check_constraint_ends(std::size_t from_node, std::size_t to_node, std::size_t node_count,
                           const std::string& where) {
  check_node_id(from_node, node_count, where);
  check_node_id(to_node, node_count, where);
  if (from_node == to_node) throw std::invalid_argument(where + ": from_node == to_node");
}

ceres::LossFunction* make_constraint_loss(double huber_scale, bool is_loop_closure, bool robust_local_constraints) {
  const bool robust = huber_scale > 0.0 && (is_loop_closure || robust_local_constraints);
  return robust ? new ceres::HuberLoss(huber_scale) : nullptr;
}

ceres::Problem::Options owning_problem_options() {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  return options;
}

LevenbergMarquardtOutcome solve_levenberg_marquardt(ceres::Problem& problem, int max_iterations, int num_threads) {
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = max_iterations;
  solver_options.num_threads = num_threads;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  std::string why;
  if (!solver_options.IsValid(&why)) {
    solver_options.linear_solver_type = ceres::DENSE_QR;  // Ceres built without a sparse backend
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  LevenbergMarquardtOutcome out;
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.usable = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  out.message = summary.message;
  return out;
}

}  // namespace cairn::mapping::detail
