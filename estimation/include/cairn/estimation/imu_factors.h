#pragma once
// Ceres cost functions for the IMU terms of the wheel-inertial odometry (thesis eq. 5.1-5.4).
//
// Parameter blocks of a state (all in the odometry frame, gravity along -z by default):
//   position p [3] (m), rotation q [4] quaternion R_odom_imu in Eigen memory order (x, y, z, w) to be
//   used with ceres::EigenQuaternionManifold, velocity v [3] (m/s), bias b [6] = (gyro rad/s, accel m/s²).
//
// The preintegration cost takes blocks (p_i, q_i, v_i, b_i, p_j, q_j, v_j) and returns 9 whitened residuals
//   r_R = Log(ΔR(b_i)^T R_i^T R_j)                              (eq. 5.3)
//   r_v = R_i^T (v_j - v_i - g Δt) - Δv(b_i)                      (eq. 5.1)
//   r_p = R_i^T (p_j - p_i - v_i Δt - ½ g Δt²) - Δp(b_i)           (eq. 5.2)
// where ΔR, Δv, Δp are bias-corrected to first order from the preintegration's linearisation bias,
// and the vector is multiplied by the upper Cholesky factor of the inverse preintegration covariance.
// The bias cost takes (b_i, b_j) and returns 6 residuals (b_j - b_i) / (density · sqrt(Δt)) (eq. 5.4).
// Derivatives: automatic (Ceres Jets through cairn/estimation/so3.h).
//
// The factories return a new object owned by the caller (normally handed to ceres::Problem). They throw
// std::invalid_argument if the preintegration spans no time or its covariance is not positive definite.

#include <Eigen/Core>

#include "cairn/estimation/imu_preintegration.h"

namespace ceres {
class CostFunction;
}  // namespace ceres

namespace cairn::estimation {

inline const Eigen::Vector3d kDefaultGravity_m_s2(0.0, 0.0, -9.80665);

ceres::CostFunction* make_imu_preintegration_cost(const ImuPreintegration& preintegration,
                                                  const Eigen::Vector3d& gravity_m_s2 = kDefaultGravity_m_s2);

ceres::CostFunction* make_bias_random_walk_cost(const ImuNoiseOptions& noise, double delta_time_s);

}  // namespace cairn::estimation
