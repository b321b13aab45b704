#pragma once
// Small SO(3) helpers for the estimators: the exponential and logarithm maps, the hat operator and the
// right Jacobian (Forster et al. 2017, eq. 7-9). Rotation vectors are axis * angle in radians.
//
// The quaternion forms are templated on the scalar so Ceres automatic differentiation can run through
// them (T = double or ceres::Jet). Near the identity they switch to a Taylor expansion, so that they and
// their derivatives stay finite at exactly zero rotation (a Jet through sqrt(0) would not).
// log_quaternion() returns the shortest rotation vector (angle in [0, pi]); it accepts either sign of q.
// Inputs must be unit quaternions; nothing here renormalises.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cairn::estimation::so3 {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

// Below this squared angle (rad^2) the series expansions are used.
inline constexpr double kSmallAngleSquared = 1e-12;

// [v]x: hat(v) * w == v.cross(w).
template <typename T>
Matrix3<T> hat(const Vector3<T>& v) {
  Matrix3<T> m;
  m << T(0), -v.z(), v.y(),  //
      v.z(), T(0), -v.x(),   //
      -v.y(), v.x(), T(0);
  return m;
}

// Exp: rotation vector -> unit quaternion.
template <typename T>
Eigen::Quaternion<T> exp_quaternion(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = phi.squaredNorm();
  if (theta_sq < T(kSmallAngleSquared)) {
    // cos(theta/2) ~ 1 - theta^2/8, sin(theta/2)/theta ~ 1/2 - theta^2/48.
    const T w = T(1) - theta_sq / T(8);
    const T k = T(0.5) - theta_sq / T(48);
    return Eigen::Quaternion<T>(w, k * phi.x(), k * phi.y(), k * phi.z());
  }
  const T theta = sqrt(theta_sq);
  const T half = theta / T(2);
  const T k = sin(half) / theta;
  return Eigen::Quaternion<T>(cos(half), k * phi.x(), k * phi.y(), k * phi.z());
}

// Log: unit quaternion -> rotation vector (shortest, angle <= pi).
template <typename T>
Vector3<T> log_quaternion(const Eigen::Quaternion<T>& q_in) {
  using std::atan2;
  using std::sqrt;
  Eigen::Quaternion<T> q = q_in;
  if (q.w() < T(0)) {
    q.coeffs() = -q.coeffs();
  }
  const Vector3<T> v = q.vec();
  const T n_sq = v.squaredNorm();
  if (n_sq < T(kSmallAngleSquared)) {
    // 2 atan(n / w) / n ~ (2 / w) (1 - n^2 / (3 w^2)).
    const T w = q.w();
    return (T(2) / w) * (T(1) - n_sq / (T(3) * w * w)) * v;
  }
  const T n = sqrt(n_sq);
  return (T(2) * atan2(n, q.w()) / n) * v;
}

inline Eigen::Matrix3d exp_matrix(const Eigen::Vector3d& phi) { return exp_quaternion(phi).toRotationMatrix(); }

inline Eigen::Vector3d log_matrix(const Eigen::Matrix3d& rotation) {
  return log_quaternion(Eigen::Quaterniond(rotation).normalized());
}

// Right Jacobian Jr(phi): Exp(phi + d) ~ Exp(phi) Exp(Jr(phi) d) for small d.
inline Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d k = hat(phi);
  if (theta_sq < 1e-10) {
    return Eigen::Matrix3d::Identity() - 0.5 * k + (1.0 / 6.0) * k * k;
  }
  const double theta = std::sqrt(theta_sq);
  return Eigen::Matrix3d::Identity() - ((1.0 - std::cos(theta)) / theta_sq) * k +
         ((theta - std::sin(theta)) / (theta_sq * theta)) * k * k;
}

// Jr(phi)^-1: Log(Exp(phi) Exp(d)) ~ phi + Jr(phi)^-1 d for small d.
inline Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d k = hat(phi);
  if (theta_sq < 1e-10) {
    return Eigen::Matrix3d::Identity() + 0.5 * k + (1.0 / 12.0) * k * k;
  }
  const double theta = std::sqrt(theta_sq);
  return Eigen::Matrix3d::Identity() + 0.5 * k +
         (1.0 / theta_sq - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta))) * k * k;
}

}  // namespace cairn::estimation::so3
