#pragma once
// A 3D pose graph of scan and submap nodes (thesis 5.6.1, after Cartographer's sparse pose
// adjustment): every node carries T_world_node = (t, q); every constraint says where node `to`
// sits seen from node `from`. optimize() minimises eq. 5.14
//     1/2 sum_c rho( e_c^T I_c e_c ),
// with the 3D form of eq. 5.16
//     e_c = [ R_from^T (t_to - t_from) - t_meas ;  Log( q_meas^-1 * q_from^-1 * q_to ) ]
// (Log: rotation vector in rad of the error quaternion), by Levenberg-Marquardt in Ceres with
// automatic differentiation. Each node has two parameter blocks, translation (x, y, z in m) and the
// unit quaternion (Eigen's x, y, z, w order, kept on the unit sphere by Ceres'
// EigenQuaternionManifold). The residual is whitened with the upper Cholesky factor of the
// information matrix, so rho (Huber) acts on the Mahalanobis length. Huber applies to loop
// closures, and to odometry / local-match constraints only when robust_local_constraints is set.
//
// Frames: "world" is the frame the optimised poses live in; node 0 is held fixed by default, which
// fixes the gauge. Nodes without any constraint keep their pose.
// Not thread-safe; copy it to solve elsewhere (see BackgroundPoseGraphOptimizer3d).

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"

namespace cairn::mapping {

enum class PoseGraphNodeKind3d { kScan, kSubmap };
enum class PoseGraphConstraintKind3d { kOdometry, kLocalMatch, kLoopClosure };

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct PoseGraphConstraint3d {
  std::size_t from_node = 0;
  std::size_t to_node = 0;
  Rigid3d T_from_to;                            // measured pose of `to` in the frame of `from`
  Matrix6d information = Matrix6d::Identity();  // on (x, y, z in m; rotation vector in rad), SPD
  PoseGraphConstraintKind3d kind = PoseGraphConstraintKind3d::kOdometry;
};

struct PoseGraph3dOptions {
  double huber_scale = 1.0;               // Huber scale on the whitened residual of loop closures; 0 = plain least squares
  bool robust_local_constraints = false;  // also apply Huber to odometry and local-match constraints
  int max_iterations = 50;                // Levenberg-Marquardt iterations
  int num_threads = 1;                    // Ceres' threads for Jacobian evaluation and the linear solve
};

struct PoseGraphSolveSummary3d {
  double initial_cost = 0.0;  // Ceres' convention: 1/2 sum rho(...)
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;     // Ceres reported convergence (not the iteration limit)
  double solve_time_s = 0.0;  // wall time of the solve
};

class PoseGraph3d {
 public:
  // Throws std::invalid_argument for a negative Huber scale, max_iterations < 1 or num_threads < 1.
  explicit PoseGraph3d(const PoseGraph3dOptions& options);

  // Returns the new node's id (ids are dense, starting at 0). Node 0 is fixed on creation. The
  // rotation is stored normalised.
  std::size_t add_node(PoseGraphNodeKind3d kind, const Rigid3d& initial_T_world_node);
  // Throws std::out_of_range on a bad node id, std::invalid_argument if from == to, the measured
  // pose is not finite or the information matrix is not symmetric positive definite (all are
  // programming errors).
  void add_constraint(const PoseGraphConstraint3d& c);
  // Throws std::out_of_range on a bad node id.
  void set_fixed(std::size_t node, bool fixed = true);
  bool is_fixed(std::size_t node) const;

  // Solves in place. Error if Ceres fails or returns an unusable (non-finite) solution; the poses
  // are then unchanged. A graph without constraints is trivially converged.
  Result<PoseGraphSolveSummary3d> optimize();

  // All accessors taking a node id throw std::out_of_range on a bad id.
  Rigid3d pose(std::size_t node) const;
  std::vector<Rigid3d> poses() const;
  // Re-seeds a node (e.g. nodes added since the last solve, moved by the last correction).
  void set_pose(std::size_t node, const Rigid3d& T_world_node);
  PoseGraphNodeKind3d kind(std::size_t node) const;

  std::size_t node_count() const { return nodes_.size(); }
  std::size_t constraint_count() const { return constraints_.size(); }
  const std::vector<PoseGraphConstraint3d>& constraints() const { return constraints_; }
  const PoseGraph3dOptions& options() const { return options_; }

 private:
  struct Node {
    PoseGraphNodeKind3d kind;
    double translation[3];  // x, y, z: parameter block Ceres optimises
    double rotation[4];     // quaternion x, y, z, w (Eigen's storage order): parameter block
    bool fixed;
  };
  const Node& node_at(std::size_t node) const;

  PoseGraph3dOptions options_;
  std::vector<Node> nodes_;
  std::vector<PoseGraphConstraint3d> constraints_;
  std::vector<Matrix6d> sqrt_information_;  // parallel to constraints_: upper Cholesky factor U, U^T U = information
};

// Whitened residual of one constraint at the given poses (the 3D eq. 5.16 times the square-root
// information); exposed for tests and diagnostics. Its squared norm is E^2 of eq. 5.15. Throws
// std::invalid_argument if the information matrix is not symmetric positive definite.
Eigen::Matrix<double, 6, 1> pose_graph_residual_3d(const PoseGraphConstraint3d& c, const Rigid3d& T_world_from,
                                                   const Rigid3d& T_world_to);

}  // namespace cairn::mapping
