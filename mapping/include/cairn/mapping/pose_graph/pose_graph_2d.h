#pragma once
// A planar pose graph of scan and submap nodes (thesis 5.6.1, after Cartographer's sparse pose
// adjustment): every node carries T_world_node = (x, y, theta); every constraint says where node
// `to` sits seen from node `from`. optimize() minimises eq. 5.14
//     1/2 sum_c rho( e_c^T I_c e_c ),
//     e_c = T_from_to - [ R(theta_from)^T (t_to - t_from) ; wrap(theta_to - theta_from) ]   (eqs. 5.15-5.16)
// (rotational part wrapped to (-pi, pi]) with Levenberg-Marquardt in Ceres and automatic
// differentiation. The residual is whitened with the upper Cholesky factor of the information
// matrix, so rho (Huber) acts on the Mahalanobis length. Huber applies to loop closures, and to
// odometry / local-match constraints only when robust_local_constraints is set.
//
// Frames: "world" is the frame the optimised poses live in; node 0 is held fixed by default, which
// fixes the gauge. Nodes without any constraint keep their pose.
// Not thread-safe; copy it to solve elsewhere (see BackgroundPoseGraphOptimizer2d).

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"

namespace cairn::mapping {

enum class PoseGraphNodeKind2d { kScan, kSubmap };
enum class PoseGraphConstraintKind2d { kOdometry, kLocalMatch, kLoopClosure };

struct PoseGraphConstraint2d {
  std::size_t from_node = 0;
  std::size_t to_node = 0;
  Rigid2d T_from_to;                                          // measured pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // on (x m, y m, theta rad); symmetric positive definite
  PoseGraphConstraintKind2d kind = PoseGraphConstraintKind2d::kOdometry;
};

struct PoseGraph2dOptions {
  double huber_scale = 1.0;               // Huber scale on the whitened residual of loop closures; 0 = plain least squares
  bool robust_local_constraints = false;  // also apply Huber to odometry and local-match constraints
  int max_iterations = 50;                // Levenberg-Marquardt iterations
  int num_threads = 1;                    // Ceres' threads for Jacobian evaluation and the linear solve
};

struct PoseGraphSolveSummary2d {
  double initial_cost = 0.0;  // Ceres' convention: 1/2 sum rho(...)
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;     // Ceres reported convergence (not the iteration limit)
  double solve_time_s = 0.0;  // wall time of the solve
};

class PoseGraph2d {
 public:
  // Throws std::invalid_argument for a negative Huber scale, max_iterations < 1 or num_threads < 1.
  explicit PoseGraph2d(const PoseGraph2dOptions& options);

  // Returns the new node's id (ids are dense, starting at 0). Node 0 is fixed on creation.
  std::size_t add_node(PoseGraphNodeKind2d kind, const Rigid2d& initial_T_world_node);
  // Throws std::out_of_range on a bad node id, std::invalid_argument if from == to or the
  // information matrix is not symmetric positive definite (both are programming errors).
  void add_constraint(const PoseGraphConstraint2d& c);
  // Throws std::out_of_range on a bad node id.
  void set_fixed(std::size_t node, bool fixed = true);
  bool is_fixed(std::size_t node) const;

  // Solves in place. Error if Ceres fails or returns an unusable solution (poses then unchanged).
  // A graph without constraints is trivially converged.
  Result<PoseGraphSolveSummary2d> optimize();

  // All accessors taking a node id throw std::out_of_range on a bad id.
  Rigid2d pose(std::size_t node) const;
  std::vector<Rigid2d> poses() const;
  // Re-seeds a node (e.g. nodes added since the last solve, moved by the last correction).
  void set_pose(std::size_t node, const Rigid2d& T_world_node);
  PoseGraphNodeKind2d kind(std::size_t node) const;
  // The parameter block (x, y, theta) exactly as stored (theta not re-normalised), for bit-exact
  // serialization; throw std::out_of_range on a bad id.
  Eigen::Vector3d raw_pose(std::size_t node) const;
  void set_raw_pose(std::size_t node, const Eigen::Vector3d& x_y_theta);

  std::size_t node_count() const { return nodes_.size(); }
  std::size_t constraint_count() const { return constraints_.size(); }
  const std::vector<PoseGraphConstraint2d>& constraints() const { return constraints_; }
  const PoseGraph2dOptions& options() const { return options_; }

 private:
  struct Node {
    PoseGraphNodeKind2d kind;
    double pose[3];  // x, y, theta: the parameter block Ceres optimises
    bool fixed;
  };
  struct StoredConstraint {
    Eigen::Matrix3d sqrt_information;  // upper Cholesky factor U with U^T U = information
  };
  const Node& node_at(std::size_t node) const;

  PoseGraph2dOptions options_;
  std::vector<Node> nodes_;
  std::vector<PoseGraphConstraint2d> constraints_;
  std::vector<StoredConstraint> whitening_;  // parallel to constraints_
};

// Whitened residual of one constraint at the given poses (eq. 5.16 times the square-root
// information); exposed for tests and diagnostics. Its squared norm is E^2 of eq. 5.15.
Eigen::Vector3d pose_graph_residual_2d(const PoseGraphConstraint2d& c, const Rigid2d& T_world_from,
                                       const Rigid2d& T_world_to);

}  // namespace cairn::mapping
