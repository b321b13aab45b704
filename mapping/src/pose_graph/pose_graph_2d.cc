#include "cairn/mapping/pose_graph/pose_graph_2d.h"

#include <chrono>
#include <cmath>
#include <numbers>

#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>

#include "pose_graph_solve.h"

namespace cairn::mapping {
namespace {

// To [-pi, pi); works on doubles and Ceres jets (floor has zero derivative).
template <typename T>
T wrap_angle(T a) {
  using std::floor;
  const double two_pi = 2.0 * std::numbers::pi;
  return a - T(two_pi) * floor((a + T(std::numbers::pi)) / T(two_pi));
}

// Eq. 5.16 whitened by U (U^T U = information); parameters (x, y, theta) of `from` and `to`.
class RelativePoseResidual {
 public:
  RelativePoseResidual(const Rigid2d& T_from_to, const Eigen::Matrix3d& sqrt_information)
      : measured_{T_from_to.translation().x(), T_from_to.translation().y(), T_from_to.angle_rad()},
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* from, const T* to, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(from[2]);
    const T s = sin(from[2]);
    const T dx = to[0] - from[0];
    const T dy = to[1] - from[1];
    T e[3];
    e[0] = T(measured_[0]) - (c * dx + s * dy);
    e[1] = T(measured_[1]) - (-s * dx + c * dy);
    e[2] = wrap_angle(T(measured_[2]) - (to[2] - from[2]));
    for (int r = 0; r < 3; ++r) {
      residual[r] = T(sqrt_information_(r, 0)) * e[0] + T(sqrt_information_(r, 1)) * e[1] +
                    T(sqrt_information_(r, 2)) * e[2];
    }
    return true;
  }

 private:
  double measured_[3];
  Eigen::Matrix3d sqrt_information_;
};

constexpr const char* kGraphName = "PoseGraph2d";

}  // namespace

PoseGraph2d::PoseGraph2d(const PoseGraph2dOptions& options) : options_(options) {
  detail::check_pose_graph_options(options.huber_scale, options.max_iterations, options.num_threads, kGraphName);
}

std::size_t PoseGraph2d::add_node(PoseGraphNodeKind2d kind, const Rigid2d& initial_T_world_node) {
  const bool first = nodes_.empty();
  nodes_.push_back({kind,
                    {initial_T_world_node.translation().x(), initial_T_world_node.translation().y(),
                     initial_T_world_node.angle_rad()},
                    first});
  return nodes_.size() - 1;
}

void PoseGraph2d::add_constraint(const PoseGraphConstraint2d& c) {
  detail::check_constraint_ends(c.from_node, c.to_node, nodes_.size(), "PoseGraph2d::add_constraint");
  const Eigen::Matrix3d u = detail::upper_cholesky_factor<3>(c.information, kGraphName);
  constraints_.push_back(c);
  whitening_.push_back({u});
}

const PoseGraph2d::Node& PoseGraph2d::node_at(std::size_t node) const {
  detail::check_node_id(node, nodes_.size(), kGraphName);
  return nodes_[node];
}

void PoseGraph2d::set_fixed(std::size_t node, bool fixed) {
  node_at(node);
  nodes_[node].fixed = fixed;
}

bool PoseGraph2d::is_fixed(std::size_t node) const { return node_at(node).fixed; }

Rigid2d PoseGraph2d::pose(std::size_t node) const {
  const Node& n = node_at(node);
  return Rigid2d({n.pose[0], n.pose[1]}, n.pose[2]);
}

std::vector<Rigid2d> PoseGraph2d::poses() const {
  std::vector<Rigid2d> out;
  out.reserve(nodes_.size());
  for (const Node& n : nodes_) out.emplace_back(Eigen::Vector2d(n.pose[0], n.pose[1]), n.pose[2]);
  return out;
}

void PoseGraph2d::set_pose(std::size_t node, const Rigid2d& T_world_node) {
  node_at(node);
  nodes_[node].pose[0] = T_world_node.translation().x();
  nodes_[node].pose[1] = T_world_node.translation().y();
  nodes_[node].pose[2] = T_world_node.angle_rad();
}

PoseGraphNodeKind2d PoseGraph2d::kind(std::size_t node) const { return node_at(node).kind; }

Eigen::Vector3d PoseGraph2d::raw_pose(std::size_t node) const {
  const Node& n = node_at(node);
  return {n.pose[0], n.pose[1], n.pose[2]};
}

void PoseGraph2d::set_raw_pose(std::size_t node, const Eigen::Vector3d& x_y_theta) {
  node_at(node);
  for (int k = 0; k < 3; ++k) nodes_[node].pose[k] = x_y_theta[k];
}

Result<PoseGraphSolveSummary2d> PoseGraph2d::optimize() {
  const auto start = std::chrono::steady_clock::now();
  if (constraints_.empty()) {
    PoseGraphSolveSummary2d trivially_converged;
    trivially_converged.converged = true;
    return trivially_converged;
  }
  // Solve on a copy of the parameters so a failed solve leaves the graph untouched.
  std::vector<Node> work = nodes_;
  ceres::Problem problem(detail::owning_problem_options());
  for (std::size_t i = 0; i < constraints_.size(); ++i) {
    const PoseGraphConstraint2d& c = constraints_[i];
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseResidual, 3, 3, 3>(
        new RelativePoseResidual(c.T_from_to, whitening_[i].sqrt_information));
    ceres::LossFunction* loss = detail::make_constraint_loss(
        options_.huber_scale, c.kind == PoseGraphConstraintKind2d::kLoopClosure, options_.robust_local_constraints);
    problem.AddResidualBlock(cost, loss, work[c.from_node].pose, work[c.to_node].pose);
  }
  for (Node& n : work) {
    if (n.fixed && problem.HasParameterBlock(n.pose)) problem.SetParameterBlockConstant(n.pose);
  }
  const detail::LevenbergMarquardtOutcome solved =
      detail::solve_levenberg_marquardt(problem, options_.max_iterations, options_.num_threads);
  if (!solved.usable) return Error{"pose graph optimisation failed: " + solved.message};
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    nodes_[i].pose[0] = work[i].pose[0];
    nodes_[i].pose[1] = work[i].pose[1];
    nodes_[i].pose[2] = wrap_angle(work[i].pose[2]);
  }
  return detail::to_solve_summary<PoseGraphSolveSummary2d>(solved, start);
}

Eigen::Vector3d pose_graph_residual_2d(const PoseGraphConstraint2d& c, const Rigid2d& T_world_from,
                                       const Rigid2d& T_world_to) {
  const RelativePoseResidual f(c.T_from_to, detail::upper_cholesky_factor<3>(c.information, kGraphName));
  const double from[3] = {T_world_from.translation().x(), T_world_from.translation().y(), T_world_from.angle_rad()};
  const double to[3] = {T_world_to.translation().x(), T_world_to.translation().y(), T_world_to.angle_rad()};
  Eigen::Vector3d r;
  f(from, to, r.data());
  return r;
}

}  // namespace cairn::mapping
