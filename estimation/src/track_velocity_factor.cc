#include "cairn/estimation/track_velocity_factor.h"

#include <stdexcept>

#include <Eigen/Geometry>
#include <ceres/autodiff_cost_function.h>

namespace cairn::estimation {
namespace {

class TrackVelocityResidual {
 public:
  TrackVelocityResidual(const Eigen::Vector3d& measured, const Eigen::Matrix3d& rotation_base_imu,
                        const Eigen::Vector3d& inverse_sigma)
      : measured_(measured), rotation_base_imu_(rotation_base_imu), inverse_sigma_(inverse_sigma) {}

  template <typename T>
  bool operator()(const T* q, const T* v, T* residuals) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> q_odom_imu(q);
    const Eigen::Map<const Vec3> v_odom(v);
    const Vec3 v_imu = q_odom_imu.conjugate() * v_odom;
    const Vec3 predicted = rotation_base_imu_.cast<T>() * v_imu;
    for (int k = 0; k < 3; ++k) {
      residuals[k] = (predicted[k] - T(measured_[k])) * T(inverse_sigma_[k]);
    }
    return true;
  }

 private:
  Eigen::Vector3d measured_;
  Eigen::Matrix3d rotation_base_imu_;
  Eigen::Vector3d inverse_sigma_;
};

}  // namespace

void validate(const TrackVelocityOptions& options) {
  if (!(options.forward_velocity_sigma_m_s > 0.0)) {
    throw std::invalid_argument("TrackVelocityOptions.forward_velocity_sigma_m_s must be > 0");
  }
  if (!(options.lateral_velocity_sigma_m_s > 0.0)) {
    throw std::invalid_argument("TrackVelocityOptions.lateral_velocity_sigma_m_s must be > 0");
  }
  if (!(options.vertical_velocity_sigma_m_s > 0.0)) {
    throw std::invalid_argument("TrackVelocityOptions.vertical_velocity_sigma_m_s must be > 0");
  }
}

Eigen::Vector3d imu_velocity_in_base_from_tracks(double left_velocity_m_s, double right_velocity_m_s,
                                                 const Eigen::Vector3d& angular_velocity_imu_rad_s,
                                                 const Rigid3d& T_base_imu) {
  const Eigen::Vector3d omega_base = T_base_imu.rotation() * angular_velocity_imu_rad_s;
  return Eigen::Vector3d(0.5 * (left_velocity_m_s + right_velocity_m_s), 0.0, 0.0) +
         omega_base.cross(T_base_imu.translation());
}

ceres::CostFunction* make_track_velocity_cost(const Eigen::Vector3d& imu_velocity_in_base_m_s,
                                              const TrackVelocityOptions& options) {
  validate(options);
  const Eigen::Vector3d inverse_sigma(1.0 / options.forward_velocity_sigma_m_s,
                                      1.0 / options.lateral_velocity_sigma_m_s,
                                      1.0 / options.vertical_velocity_sigma_m_s);
  return new ceres::AutoDiffCostFunction<TrackVelocityResidual, 3, 4, 3>(new TrackVelocityResidual(
      imu_velocity_in_base_m_s, options.T_base_imu.rotation().toRotationMatrix(), inverse_sigma));
}

}  // namespace cairn::estimation
