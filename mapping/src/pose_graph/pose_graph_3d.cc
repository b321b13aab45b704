#include "cairn/mapping/pose_graph/pose_graph_3d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>

#include "pose_graph_solve.h"

namespace cairn::mapping {
namespace {

// The 3D eq. 5.16 whitened by U (U^T U = information). Parameter blocks: translation of `from`,
// quaternion of `from` (x, y, z, w), translation of `to`, quaternion of `to`.
class RelativePoseResidual3d {
 public:
  RelativePoseResidual3d(const Rigid3d& T_from_to, const Matrix6d& sqrt_information)
      : measured_translation_(T_from_to.translation()),
        measured_rotation_inverse_(T_from_to.rotation().conjugate()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* from_translation, const T* from_rotation, const T* to_translation, const T* to_rotation,
                  T* residual) const {
    using Vector3T = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vector3T> t_from(from_translation);
    const Eigen::Map<const Eigen::Quaternion<T>> q_from(from_rotation);
    const Eigen::Map<const Vector3T> t_to(to_translation);
    const Eigen::Map<const Eigen::Quaternion<T>> q_to(to_rotation);

    const Eigen::Quaternion<T> q_from_inverse = q_from.conjugate();  // unit quaternions on the manifold
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = q_from_inverse * (t_to - t_from) - measured_translation_.template cast<T>();
    const Eigen::Quaternion<T> q_error = measured_rotation_inverse_.template cast<T>() * (q_from_inverse * q_to);
    // Ceres' conversion takes (w, x, y, z), picks the angle in [-pi, pi] (so q and -q agree) and
    // stays differentiable at the identity.
    const T q_error_wxyz[4] = {q_error.w(), q_error.x(), q_error.y(), q_error.z()};
    T rotation_vector[3];
    ceres::QuaternionToAngleAxis(q_error_wxyz, rotation_vector);
    for (int k = 0; k < 3; ++k) e[3 + k] = rotation_vector[k];

    Eigen::Map<Eigen::Matrix<T, 6, 1>> whitened(residual);
    whitened = sqrt_information_.template cast<T>() * e;
    return true;
  }

 private:
  Eigen::Vector3d measured_translation_;
  Eigen::Quaterniond measured_rotation_inverse_;
  Matrix6d sqrt_information_;
};

constexpr const char* kGraphName = "PoseGraph3d";

}  // namespace

PoseGraph3d::PoseGraph3d(const PoseGraph3dOptions& options) : options_(options) {
  detail::check_pose_graph_options(options.huber_scale, options.max_iterations, options.num_threads, kGraphName);
}

std::size_t PoseGraph3d::add_node(PoseGraphNodeKind3d kind, const Rigid3d& initial_T_world_node) {
  nodes_.push_back({kind, {}, {}, nodes_.empty()});
  set_pose(nodes_.size() - 1, initial_T_world_node);
  return nodes_.size() - 1;
}

void PoseGraph3d::add_constraint(const PoseGraphConstraint3d& c) {
  detail::check_constraint_ends(c.from_node, c.to_node, nodes_.size(), "PoseGraph3d::add_constraint");
  if (!c.T_from_to.translation().allFinite() || !c.T_from_to.rotation().coeffs().allFinite()) {
    throw std::invalid_argument("PoseGraph3d::add_constraint: measured pose must be finite");
  }
  const Matrix6d u = detail::upper_cholesky_factor<6>(c.information, kGraphName);
  constraints_.push_back(c);
  sqrt_information_.push_back(u);
}

const PoseGraph3d::Node& PoseGraph3d::node_at(std::size_t node) const {
  detail::check_node_id(node, nodes_.size(), kGraphName);
  return nodes_[node];
}

void PoseGraph3d::set_fixed(std::size_t node, bool fixed) {
  node_at(node);
  nodes_[node].fixed = fixed;
}

bool PoseGraph3d::is_fixed(std::size_t node) const { return node_at(node).fixed; }

Rigid3d PoseGraph3d::pose(std::size_t node) const {
  const Node& n = node_at(node);
  return Rigid3d(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]),
                 Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
}

std::vector<Rigid3d> PoseGraph3d::poses() const {
  std::vector<Rigid3d> out;
  out.reserve(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) out.push_back(pose(i));
  return out;
}

void PoseGraph3d::set_pose(std::size_t node, const Rigid3d& T_world_node) {
  node_at(node);
  const Eigen::Quaterniond q = T_world_node.rotation().normalized();
  for (int k = 0; k < 3; ++k) nodes_[node].translation[k] = T_world_node.translation()[k];
  for (int k = 0; k < 4; ++k) nodes_[node].rotation[k] = q.coeffs()[k];  // Eigen's coeffs() is x, y, z, w
}

PoseGraphNodeKind3d PoseGraph3d::kind(std::size_t node) const { return node_at(node).kind; }

Result<PoseGraphSolveSummary3d> PoseGraph3d::optimize() {
  const auto start = std::chrono::steady_clock::now();
  if (constraints_.empty()) {
    PoseGraphSolveSummary3d trivially_converged;
    trivially_converged.converged = true;
    return trivially_converged;
  }
  // Solve on a copy of the parameters so a failed solve leaves the graph untouched.
  std::vector<Node> work = nodes_;
  ceres::Problem problem(detail::owning_problem_options());
  for (std::size_t i = 0; i < constraints_.size(); ++i) {
    const PoseGraphConstraint3d& c = constraints_[i];
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseResidual3d, 6, 3, 4, 3, 4>(
        new RelativePoseResidual3d(c.T_from_to, sqrt_information_[i]));
    ceres::LossFunction* loss = detail::make_constraint_loss(
        options_.huber_scale, c.kind == PoseGraphConstraintKind3d::kLoopClosure, options_.robust_local_constraints);
    Node& from = work[c.from_node];
    Node& to = work[c.to_node];
    problem.AddResidualBlock(cost, loss, from.translation, from.rotation, to.translation, to.rotation);
  }
  for (Node& n : work) {
    if (!problem.HasParameterBlock(n.rotation)) continue;
    problem.SetManifold(n.rotation, new ceres::EigenQuaternionManifold);
    if (n.fixed) {
      problem.SetParameterBlockConstant(n.translation);
      problem.SetParameterBlockConstant(n.rotation);
    }
  }
  const detail::LevenbergMarquardtOutcome solved =
      detail::solve_levenberg_marquardt(problem, options_.max_iterations, options_.num_threads);
  if (!solved.usable) return Error{"pose graph optimisation failed: " + solved.message};
  for (const Node& n : work) {
    const bool finite = std::all_of(std::begin(n.translation), std::end(n.translation),
                                    [](double v) { return std::isfinite(v); }) &&
                        std::all_of(std::begin(n.rotation), std::end(n.rotation),
                                    [](double v) { return std::isfinite(v); });
    if (!finite) return Error{"pose graph optimisation returned a non-finite pose"};
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Eigen::Quaterniond q(work[i].rotation[3], work[i].rotation[0], work[i].rotation[1], work[i].rotation[2]);
    set_pose(i, Rigid3d(Eigen::Vector3d(work[i].translation[0], work[i].translation[1], work[i].translation[2]), q));
  }
  return detail::to_solve_summary<PoseGraphSolveSummary3d>(solved, start);
}

Eigen::Matrix<double, 6, 1> pose_graph_residual_3d(const PoseGraphConstraint3d& c, const Rigid3d& T_world_from,
                                                   const Rigid3d& T_world_to) {
  const RelativePoseResidual3d f(c.T_from_to, detail::upper_cholesky_factor<6>(c.information, kGraphName));
  const Eigen::Quaterniond q_from = T_world_from.rotation().normalized();
  const Eigen::Quaterniond q_to = T_world_to.rotation().normalized();
  Eigen::Matrix<double, 6, 1> r;
  f(T_world_from.translation().data(), q_from.coeffs().data(), T_world_to.translation().data(), q_to.coeffs().data(),
    r.data());
  return r;
}

}  // namespace cairn::mapping
