#include "cairn/estimation/imu_factors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <ceres/autodiff_cost_function.h>

#include "cairn/estimation/so3.h"

namespace cairn::estimation {
namespace {

class ImuPreintegrationResidual {
 public:
  ImuPreintegrationResidual(const ImuPreintegration& pre, const Eigen::Vector3d& gravity)
      : delta_rotation_(pre.delta_rotation()),
        delta_velocity_(pre.delta_velocity_m_s()),
        delta_position_(pre.delta_position_m()),
        d_rotation_d_bg_(pre.d_rotation_d_gyro_bias()),
        d_velocity_d_bg_(pre.d_velocity_d_gyro_bias()),
        d_velocity_d_ba_(pre.d_velocity_d_accel_bias()),
        d_position_d_bg_(pre.d_position_d_gyro_bias()),
        d_position_d_ba_(pre.d_position_d_accel_bias()),
        bias_gyro_(pre.linearisation_bias().gyro_rad_s),
        bias_accel_(pre.linearisation_bias().accel_m_s2),
        gravity_(gravity),
        dt_(pre.delta_time_s()) {
    const Eigen::Matrix<double, 9, 9> covariance = pre.covariance();
    // A small floor keeps an almost noise-free (e.g. simulated) preintegration well conditioned.
    const Eigen::Matrix<double, 9, 9> regularised =
        covariance + Eigen::Matrix<double, 9, 9>::Identity() * 1e-12;
    const Eigen::LLT<Eigen::Matrix<double, 9, 9>> llt(regularised.inverse());
    if (llt.info() != Eigen::Success) {
      throw std::invalid_argument("IMU preintegration covariance is not positive definite");
    }
    sqrt_information_ = llt.matrixU();
  }

  template <typename T>
  bool operator()(const T* p_i, const T* q_i, const T* v_i, const T* b_i, const T* p_j, const T* q_j,
                  const T* v_j, T* residuals) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vec3> pi(p_i);
    const Eigen::Map<const Eigen::Quaternion<T>> qi(q_i);
    const Eigen::Map<const Vec3> vi(v_i);
    const Eigen::Map<const Vec3> bg(b_i);
    const Eigen::Map<const Vec3> ba(b_i + 3);
    const Eigen::Map<const Vec3> pj(p_j);
    const Eigen::Map<const Eigen::Quaternion<T>> qj(q_j);
    const Eigen::Map<const Vec3> vj(v_j);

    const Vec3 dbg = bg - bias_gyro_.cast<T>();
    const Vec3 dba = ba - bias_accel_.cast<T>();
    const Vec3 rotation_correction = d_rotation_d_bg_.cast<T>() * dbg;
    const Eigen::Quaternion<T> delta_r = delta_rotation_.cast<T>() * so3::exp_quaternion(rotation_correction);
    const Vec3 delta_v = delta_velocity_.cast<T>() + d_velocity_d_bg_.cast<T>() * dbg + d_velocity_d_ba_.cast<T>() * dba;
    const Vec3 delta_p = delta_position_.cast<T>() + d_position_d_bg_.cast<T>() * dbg + d_position_d_ba_.cast<T>() * dba;

    const Eigen::Quaternion<T> qi_inv = qi.conjugate();
    const Vec3 g = gravity_.cast<T>();
    const T dt(dt_);
    Eigen::Matrix<T, 9, 1> r;
    r.template segment<3>(0) = so3::log_quaternion(Eigen::Quaternion<T>(delta_r.conjugate() * qi_inv * qj));
    r.template segment<3>(3) = qi_inv * Vec3(vj - vi - g * dt) - delta_v;
    r.template segment<3>(6) = qi_inv * Vec3(pj - pi - vi * dt - T(0.5) * g * dt * dt) - delta_p;
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(residuals);
    out = sqrt_information_.cast<T>() * r;
    return true;
  }

 private:
  Eigen::Quaterniond delta_rotation_;
  Eigen::Vector3d delta_velocity_;
  Eigen::Vector3d delta_position_;
  Eigen::Matrix3d d_rotation_d_bg_;
  Eigen::Matrix3d d_velocity_d_bg_;
  Eigen::Matrix3d d_velocity_d_ba_;
  Eigen::Matrix3d d_position_d_bg_;
  Eigen::Matrix3d d_position_d_ba_;
  Eigen::Vector3d bias_gyro_;
  Eigen::Vector3d bias_accel_;
  Eigen::Vector3d gravity_;
  double dt_;
  Eigen::Matrix<double, 9, 9> sqrt_information_;
};

class BiasRandomWalkResidual {
 public:
  explicit BiasRandomWalkResidual(const Eigen::Matrix<double, 6, 1>& inverse_sigma) : inverse_sigma_(inverse_sigma) {}

  template <typename T>
  bool operator()(const T* b_i, const T* b_j, T* residuals) const {
    for (int k = 0; k < 6; ++k) {
      residuals[k] = (b_j[k] - b_i[k]) * T(inverse_sigma_[k]);
    }
    return true;
  }

 private:
  Eigen::Matrix<double, 6, 1> inverse_sigma_;
};

}  // namespace

ceres::CostFunction* make_imu_preintegration_cost(const ImuPreintegration& preintegration,
                                                  const Eigen::Vector3d& gravity_m_s2) {
  if (!(preintegration.delta_time_s() > 0.0)) {
    throw std::invalid_argument("IMU preintegration spans no time");
  }
  return new ceres::AutoDiffCostFunction<ImuPreintegrationResidual, 9, 3, 4, 3, 6, 3, 4, 3>(
      new ImuPreintegrationResidual(preintegration, gravity_m_s2));
}

ceres::CostFunction* make_bias_random_walk_cost(const ImuNoiseOptions& noise, double delta_time_s) {
  if (!(delta_time_s > 0.0)) {
    throw std::invalid_argument("bias random walk spans no time");
  }
  // A floor on the sigma keeps a zero random walk density from producing infinite weights.
  const double gyro_sigma = std::max(noise.gyro_bias_random_walk_rad_s2_sqrt_hz * std::sqrt(delta_time_s), 1e-9);
  const double accel_sigma = std::max(noise.accel_bias_random_walk_m_s3_sqrt_hz * std::sqrt(delta_time_s), 1e-9);
  Eigen::Matrix<double, 6, 1> inverse_sigma;
  inverse_sigma << 1.0 / gyro_sigma, 1.0 / gyro_sigma, 1.0 / gyro_sigma, 1.0 / accel_sigma, 1.0 / accel_sigma,
      1.0 / accel_sigma;
  return new ceres::AutoDiffCostFunction<BiasRandomWalkResidual, 6, 6, 6>(new BiasRandomWalkResidual(inverse_sigma));
}

}  // namespace cairn::estimation
