#include "cairn/estimation/imu_preintegration.h"

#include <cmath>
#include <stdexcept>

#include "cairn/estimation/so3.h"

namespace cairn::estimation {

ImuPreintegration::ImuPreintegration(const ImuNoiseOptions& noise, const ImuBias& bias, Time start_time,
                                     const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2)
    : noise_(noise), bias_(bias), start_time_(start_time), end_time_(start_time) {
  if (!(noise.gyro_noise_density_rad_s_sqrt_hz >= 0.0) || !(noise.accel_noise_density_m_s2_sqrt_hz >= 0.0) ||
      !(noise.gyro_bias_random_walk_rad_s2_sqrt_hz >= 0.0) || !(noise.accel_bias_random_walk_m_s3_sqrt_hz >= 0.0)) {
    throw std::invalid_argument("ImuNoiseOptions: noise densities must be >= 0");
  }
  samples_.push_back({start_time, gyro_rad_s, accel_m_s2});
}

Result<void> ImuPreintegration::integrate(Time time, const Eigen::Vector3d& gyro_rad_s,
                                          const Eigen::Vector3d& accel_m_s2) {
  if (time <= end_time_) {
    return Error{"IMU sample not after the previous one"};
  }
  if (!gyro_rad_s.allFinite() || !accel_m_s2.allFinite()) {
    return Error{"non-finite IMU sample"};
  }
  samples_.push_back({time, gyro_rad_s, accel_m_s2});
  step(samples_[samples_.size() - 2], samples_.back());
  end_time_ = time;
  return {};
}

void ImuPreintegration::reset_increments() {
  delta_rotation_ = Eigen::Quaterniond::Identity();
  delta_velocity_.setZero();
  delta_position_.setZero();
  covariance_.setZero();
  d_rotation_d_bg_.setZero();
  d_velocity_d_bg_.setZero();
  d_velocity_d_ba_.setZero();
  d_position_d_bg_.setZero();
  d_position_d_ba_.setZero();
}

void ImuPreintegration::reintegrate(const ImuBias& bias) {
  bias_ = bias;
  reset_increments();
  for (std::size_t k = 1; k < samples_.size(); ++k) {
    step(samples_[k - 1], samples_[k]);
  }
}

void ImuPreintegration::step(const Sample& from, const Sample& to) {
  const double dt = (to.time - from.time).to_seconds();
  const Eigen::Vector3d omega = 0.5 * (from.gyro + to.gyro) - bias_.gyro_rad_s;
  const Eigen::Vector3d a0 = from.accel - bias_.accel_m_s2;
  const Eigen::Vector3d a1 = to.accel - bias_.accel_m_s2;
  const Eigen::Vector3d phi = omega * dt;
  const Eigen::Quaterniond dq = so3::exp_quaternion(phi);
  const Eigen::Matrix3d d_rotation = dq.toRotationMatrix();
  const Eigen::Matrix3d rotation_k = delta_rotation_.toRotationMatrix();
  const Eigen::Matrix3d rotation_k1 = rotation_k * d_rotation;
  const Eigen::Vector3d accel = 0.5 * (rotation_k * a0 + rotation_k1 * a1);
  const Eigen::Matrix3d jr = so3::right_jacobian(phi);

  // Covariance (first-order error model at the midpoint rates), before the Jacobians change.
  const Eigen::Vector3d accel_in_k = 0.5 * (a0 + d_rotation * a1);
  const Eigen::Matrix3d ra_hat = rotation_k * so3::hat(accel_in_k);
  Matrix9d a = Matrix9d::Identity();
  a.block<3, 3>(0, 0) = d_rotation.transpose();
  a.block<3, 3>(3, 0) = -ra_hat * dt;
  a.block<3, 3>(6, 0) = -0.5 * ra_hat * dt * dt;
  a.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 3> b_gyro = Eigen::Matrix<double, 9, 3>::Zero();
  b_gyro.block<3, 3>(0, 0) = jr * dt;
  Eigen::Matrix<double, 9, 3> b_accel = Eigen::Matrix<double, 9, 3>::Zero();
  b_accel.block<3, 3>(3, 0) = rotation_k * dt;
  b_accel.block<3, 3>(6, 0) = 0.5 * rotation_k * dt * dt;
  const double gyro_var = noise_.gyro_noise_density_rad_s_sqrt_hz * noise_.gyro_noise_density_rad_s_sqrt_hz / dt;
  const double accel_var =
      noise_.accel_noise_density_m_s2_sqrt_hz * noise_.accel_noise_density_m_s2_sqrt_hz / dt;
  covariance_ = a * covariance_ * a.transpose() + gyro_var * b_gyro * b_gyro.transpose() +
                accel_var * b_accel * b_accel.transpose();

  // Bias Jacobians: exact derivatives of the midpoint scheme.
  const Eigen::Matrix3d d_rotation_d_bg_next = d_rotation.transpose() * d_rotation_d_bg_ - jr * dt;
  const Eigen::Matrix3d d_accel_d_bg =
      -0.5 * (rotation_k * so3::hat(a0) * d_rotation_d_bg_ + rotation_k1 * so3::hat(a1) * d_rotation_d_bg_next);
  const Eigen::Matrix3d d_accel_d_ba = -0.5 * (rotation_k + rotation_k1);
  d_position_d_bg_ += d_velocity_d_bg_ * dt + 0.5 * d_accel_d_bg * dt * dt;
  d_position_d_ba_ += d_velocity_d_ba_ * dt + 0.5 * d_accel_d_ba * dt * dt;
  d_velocity_d_bg_ += d_accel_d_bg * dt;
  d_velocity_d_ba_ += d_accel_d_ba * dt;
  d_rotation_d_bg_ = d_rotation_d_bg_next;

  delta_position_ += delta_velocity_ * dt + 0.5 * accel * dt * dt;
  delta_velocity_ += accel * dt;
  delta_rotation_ = (delta_rotation_ * dq).normalized();
}

Eigen::Matrix<double, 6, 6> ImuPreintegration::bias_random_walk_covariance() const {
  const double dt = delta_time_s();
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  const double g = noise_.gyro_bias_random_walk_rad_s2_sqrt_hz;
  const double a = noise_.accel_bias_random_walk_m_s3_sqrt_hz;
  c.diagonal() << g * g * dt, g * g * dt, g * g * dt, a * a * dt, a * a * dt, a * a * dt;
  return c;
}

PreintegratedDelta ImuPreintegration::corrected(const ImuBias& bias) const {
  const Eigen::Vector3d dg = bias.gyro_rad_s - bias_.gyro_rad_s;
  const Eigen::Vector3d da = bias.accel_m_s2 - bias_.accel_m_s2;
  PreintegratedDelta out;
  out.rotation = (delta_rotation_ * so3::exp_quaternion(Eigen::Vector3d(d_rotation_d_bg_ * dg))).normalized();
  out.velocity_m_s = delta_velocity_ + d_velocity_d_bg_ * dg + d_velocity_d_ba_ * da;
  out.position_m = delta_position_ + d_position_d_bg_ * dg + d_position_d_ba_ * da;
  return out;
}

}  // namespace cairn::estimation
