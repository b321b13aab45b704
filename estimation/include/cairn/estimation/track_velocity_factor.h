#pragma once
// The track (or wheel) encoder velocity as a unary factor on a state's velocity (thesis eq. 5.5,
// r_j^v = v_j^enc - v_j), expressed in the IMU frame.
//
// Kinematic model: a tracked (skid-steer) base moves along its own x axis at the mean track speed
// (left + right) / 2 and neither sideways nor vertically. The IMU sits at T_base_imu (its pose in the
// base frame), so the velocity of the IMU point, in base axes, is
//   u = ((left + right) / 2, 0, 0) + ω_base × t_base_imu,   ω_base = R_base_imu · ω_imu (bias-corrected gyro).
// The residual compares that with the state, in base axes so every axis has its own stiffness:
//   r = diag(1/σ_forward, 1/σ_lateral, 1/σ_vertical) · (R_base_imu R_odom_imu^T v_odom - u).
// σ_forward is the slip tolerance; σ_lateral and σ_vertical set how stiff the zero-velocity constraints
// of the non-holonomic model are. A robust loss (Huber at huber_threshold_sigma, in sigma units) limits
// the pull of the factor while the tracks slip; the window adds it, this file does not.
//
// Parameter blocks: rotation q [4] (R_odom_imu, Eigen order x, y, z, w) and velocity v [3] (odom frame).

#include <Eigen/Core>

#include "cairn/core/transform.h"

namespace ceres {
class CostFunction;
}  // namespace ceres

namespace cairn::estimation {

struct TrackVelocityOptions {
  Rigid3d T_base_imu;                        // pose of the IMU in the base frame (extrinsic calibration)
  double forward_velocity_sigma_m_s = 0.05;   // slip tolerance along the driving direction; > 0
  double lateral_velocity_sigma_m_s = 0.02;   // stiffness of the zero sideways velocity; > 0
  double vertical_velocity_sigma_m_s = 0.02;  // stiffness of the zero vertical velocity; > 0
  double huber_threshold_sigma = 3.0;         // robust loss threshold in sigmas; <= 0 disables it
};

// Throws std::invalid_argument naming the field if a sigma is not > 0.
void validate(const TrackVelocityOptions& options);

// u above: velocity of the IMU point in base axes (m/s), from the track speeds and the IMU angular rate.
Eigen::Vector3d imu_velocity_in_base_from_tracks(double left_velocity_m_s, double right_velocity_m_s,
                                                 const Eigen::Vector3d& angular_velocity_imu_rad_s,
                                                 const Rigid3d& T_base_imu);

// New cost (owned by the caller) with 3 residuals on blocks (q, v). Throws like validate().
ceres::CostFunction* make_track_velocity_cost(const Eigen::Vector3d& imu_velocity_in_base_m_s,
                                              const TrackVelocityOptions& options);

}  // namespace cairn::estimation
