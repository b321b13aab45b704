#include "window_factors.h"

#include <ceres/autodiff_cost_function.h>

#include "cairn/estimation/so3.h"

namespace cairn::estimation::internal {
namespace {

class StatePriorResidual {
 public:
  StatePriorResidual(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Eigen::Vector3d& v,
                     const Eigen::Matrix<double, 6, 1>& b, const StatePriorSigmas& s)
      : p_(p), q_(q), v_(v), b_(b), s_(s) {}

  template <typename T>
  bool operator()(const T* p, const T* q, const T* v, const T* b, T* r) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Vec3 dr = so3::log_quaternion(Eigen::Quaternion<T>(q_.cast<T>().conjugate() * rotation));
    for (int k = 0; k < 3; ++k) {
      r[k] = (p[k] - T(p_[k])) / T(s_.position_m);
      r[3 + k] = dr[k] / T(s_.rotation_rad);
      r[6 + k] = (v[k] - T(v_[k])) / T(s_.velocity_m_s);
      r[9 + k] = (b[k] - T(b_[k])) / T(s_.gyro_bias_rad_s);
      r[12 + k] = (b[3 + k] - T(b_[3 + k])) / T(s_.accel_bias_m_s2);
    }
    return true;
  }

 private:
  Eigen::Vector3d p_;
  Eigen::Quaterniond q_;
  Eigen::Vector3d v_;
  Eigen::Matrix<double, 6, 1> b_;
  StatePriorSigmas s_;
};

class ZeroVelocityResidual {
 public:
  explicit ZeroVelocityResidual(double sigma) : inverse_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* v, T* r) const {
    for (int k = 0; k < 3; ++k) {
      r[k] = v[k] * T(inverse_sigma_);
    }
    return true;
  }

 private:
  double inverse_sigma_;
};

class ZeroMotionResidual {
 public:
  ZeroMotionResidual(double sigma_rad, double sigma_m) : inverse_rad_(1.0 / sigma_rad), inverse_m_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* p_i, const T* q_i, const T* p_j, const T* q_j, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qi(q_i);
    const Eigen::Map<const Eigen::Quaternion<T>> qj(q_j);
    const Eigen::Matrix<T, 3, 1> dr = so3::log_quaternion(Eigen::Quaternion<T>(qi.conjugate() * qj));
    for (int k = 0; k < 3; ++k) {
      r[k] = dr[k] * T(inverse_rad_);
      r[3 + k] = (p_j[k] - p_i[k]) * T(inverse_m_);
    }
    return true;
  }

 private:
  double inverse_rad_;
  double inverse_m_;
};

}  // namespace

ceres::CostFunction* make_state_prior_cost(const Eigen::Vector3d& position, const Eigen::Quaterniond& rotation,
                                           const Eigen::Vector3d& velocity, const Eigen::Matrix<double, 6, 1>& bias,
                                           const StatePriorSigmas& sigmas) {
  return new ceres::AutoDiffCostFunction<StatePriorResidual, 15, 3, 4, 3, 6>(
      new StatePriorResidual(position, rotation, velocity, bias, sigmas));
}

ceres::CostFunction* make_zero_velocity_cost(double sigma_m_s) {
  return new ceres::AutoDiffCostFunction<ZeroVelocityResidual, 3, 3>(new ZeroVelocityResidual(sigma_m_s));
}

ceres::CostFunction* make_zero_motion_cost(double sigma_rad, double sigma_m) {
  return new ceres::AutoDiffCostFunction<ZeroMotionResidual, 6, 3, 4, 3, 4>(new ZeroMotionResidual(sigma_rad, sigma_m));
}

}  // namespace cairn::estimation::internal
