#pragma once
// On-manifold IMU preintegration between two states i and j (Forster et al., "On-Manifold Preintegration
// for Real-Time Visual-Inertial Odometry", T-RO 2017), the Δx_ij^pre of thesis section 5.4.
//
// Frames and conventions: gyro and accelerometer samples are in the IMU frame; the accelerometer measures
// specific force a = R^T (acc_world - g). The increments are expressed in the IMU frame of state i:
//   ΔR_ij = R_i^T R_j,  Δv_ij = R_i^T (v_j - v_i - g Δt),  Δp_ij = R_i^T (p_j - p_i - v_i Δt - ½ g Δt²),
// so that, evaluated at the true bias, the residuals of thesis eq. 5.1-5.3 vanish.
//
// Integration scheme: midpoint. Between consecutive samples k and k+1 (dt = t_{k+1} - t_k):
//   ω̄ = ½(ω_k + ω_{k+1}) - b_g,   ΔR_{k+1} = ΔR_k Exp(ω̄ dt),
//   ā = ½(ΔR_k (a_k - b_a) + ΔR_{k+1} (a_{k+1} - b_a)),
//   Δp_{k+1} = Δp_k + Δv_k dt + ½ ā dt²,   Δv_{k+1} = Δv_k + ā dt.
// The bias Jacobians are the exact first-order derivatives of this scheme (so first-order bias correction
// matches re-integration to second order in the bias change). The 9x9 covariance of [δφ, δv, δp] uses
// Forster's first-order error model (his eq. 62-63) evaluated at the midpoint rates, with discrete noise
// covariances σ²/dt from the continuous noise densities; the bias random walk is kept apart (thesis eq.
// 5.4 is a separate residual, see bias_random_walk_covariance()).
//
// A preintegration is started by the sample at t_i and extended by every later sample up to t_j; state
// times therefore coincide with IMU sample times. Not thread-safe; a plain value (copyable).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::estimation {

// Continuous-time IMU noise model (datasheet values; the defaults are a mid-range MEMS IMU).
struct ImuNoiseOptions {
  double gyro_noise_density_rad_s_sqrt_hz = 2e-4;     // white noise of the rate gyro
  double accel_noise_density_m_s2_sqrt_hz = 2e-3;     // white noise of the accelerometer
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 2e-5;  // drift of the gyro bias
  double accel_bias_random_walk_m_s3_sqrt_hz = 3e-4;   // drift of the accelerometer bias
};

struct ImuBias {
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

// Increments after first-order bias correction (see ImuPreintegration::corrected()).
struct PreintegratedDelta {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // ΔR_ij
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();         // Δv_ij
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();           // Δp_ij
};

class ImuPreintegration {
 public:
  using Matrix9d = Eigen::Matrix<double, 9, 9>;
  struct Sample {
    Time time;
    Eigen::Vector3d gyro;   // rad/s, IMU frame
    Eigen::Vector3d accel;  // m/s², IMU frame (specific force)
  };

  // Starts an (empty) preintegration at the sample at `start_time`, linearised at `bias`.
  // Throws std::invalid_argument if a noise density is negative.
  ImuPreintegration(const ImuNoiseOptions& noise, const ImuBias& bias, Time start_time,
                    const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);

  // Extends the interval to the next sample. Rejects (state unchanged) a time not after the previous
  // sample and non-finite values.
  Result<void> integrate(Time time, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);

  // Integrates all stored samples again at a new linearisation bias (for large bias changes).
  void reintegrate(const ImuBias& bias);

  Time start_time() const { return start_time_; }
  Time end_time() const { return end_time_; }
  double delta_time_s() const { return (end_time_ - start_time_).to_seconds(); }
  std::size_t sample_count() const { return samples_.size(); }
  const ImuBias& linearisation_bias() const { return bias_; }
  const ImuNoiseOptions& noise() const { return noise_; }

  const Eigen::Quaterniond& delta_rotation() const { return delta_rotation_; }
  const Eigen::Vector3d& delta_velocity_m_s() const { return delta_velocity_; }
  const Eigen::Vector3d& delta_position_m() const { return delta_position_; }
  // Covariance of [δφ (rad), δv (m/s), δp (m)], right-perturbation of ΔR.
  const Matrix9d& covariance() const { return covariance_; }
  // Covariance of (b_j - b_i) = [gyro; accel] over this interval (random walk: density² Δt).
  Eigen::Matrix<double, 6, 6> bias_random_walk_covariance() const;

  // ΔR(b_g + δ) ≈ ΔR(b_g) Exp(J δ), Δv(b + δ) ≈ Δv(b) + J_g δ_g + J_a δ_a, likewise Δp.
  const Eigen::Matrix3d& d_rotation_d_gyro_bias() const { return d_rotation_d_bg_; }
  const Eigen::Matrix3d& d_velocity_d_gyro_bias() const { return d_velocity_d_bg_; }
  const Eigen::Matrix3d& d_velocity_d_accel_bias() const { return d_velocity_d_ba_; }
  const Eigen::Matrix3d& d_position_d_gyro_bias() const { return d_position_d_bg_; }
  const Eigen::Matrix3d& d_position_d_accel_bias() const { return d_position_d_ba_; }

  // Increments at `bias` by the first-order correction above (no re-integration).
  PreintegratedDelta corrected(const ImuBias& bias) const;

  // The last sample (the one at end_time()), to start the next interval with.
  const Eigen::Vector3d& last_gyro_rad_s() const { return samples_.back().gyro; }
  const Eigen::Vector3d& last_accel_m_s2() const { return samples_.back().accel; }

  // Every sample of the interval, the one at start_time() first.
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  void reset_increments();
  void step(const Sample& from, const Sample& to);

  ImuNoiseOptions noise_;
  ImuBias bias_;
  Time start_time_;
  Time end_time_;
  std::vector<Sample> samples_;

  Eigen::Quaterniond delta_rotation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d delta_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_position_ = Eigen::Vector3d::Zero();
  Matrix9d covariance_ = Matrix9d::Zero();
  Eigen::Matrix3d d_rotation_d_bg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d d_velocity_d_bg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d d_velocity_d_ba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d d_position_d_bg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d d_position_d_ba_ = Eigen::Matrix3d::Zero();
};

}  // namespace cairn::estimation
