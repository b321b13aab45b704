#pragma once
// Private cost functions of the wheel-inertial sliding window (see wheel_inertial_odometry.h):
// a prior on one state (the approximation of marginalisation), a zero-velocity update and a
// zero-motion update between two states at rest. Blocks as in imu_factors.h.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ceres {
class CostFunction;
}  // namespace ceres

namespace cairn::estimation::internal {

struct StatePriorSigmas {
  double position_m = 1e-3;
  double rotation_rad = 1e-3;
  double velocity_m_s = 0.1;
  double gyro_bias_rad_s = 1e-3;
  double accel_bias_m_s2 = 0.05;
};

// 15 residuals on blocks (p, q, v, b): deviation from the given state, divided by the sigmas.
ceres::CostFunction* make_state_prior_cost(const Eigen::Vector3d& position, const Eigen::Quaterniond& rotation,
                                           const Eigen::Vector3d& velocity, const Eigen::Matrix<double, 6, 1>& bias,
                                           const StatePriorSigmas& sigmas);

// 3 residuals on block (v): v / sigma.
ceres::CostFunction* make_zero_velocity_cost(double sigma_m_s);

// 6 residuals on blocks (p_i, q_i, p_j, q_j): [Log(R_i^T R_j) / sigma_rad, (p_j - p_i) / sigma_m].
ceres::CostFunction* make_zero_motion_cost(double sigma_rad, double sigma_m);

}  // namespace cairn::estimation::internal
