#include "cairn/sim/imu_kinematics.h"

#include <Eigen/Geometry>

namespace cairn::sim {
namespace {

// Below the trajectory's 1 ms step: the slope of the segment a time falls in.
constexpr double kVelocityDiffS = 1e-4;

Eigen::Vector3d velocity_at(const std::function<Rigid3d(double)>& T_world_imu, double t_s) {
  return (T_world_imu(t_s + kVelocityDiffS).translation() - T_world_imu(t_s - kVelocityDiffS).translation()) /
         (2.0 * kVelocityDiffS);
}

}  // namespace

ImuKinematics mean_imu_kinematics(const std::function<Rigid3d(double)>& T_world_imu, double t_s, double interval_s,
                                  double gravity_m_s2) {
  const double half = interval_s / 2.0;
  const Rigid3d before = T_world_imu(t_s - half);
  const Rigid3d now = T_world_imu(t_s);
  const Rigid3d after = T_world_imu(t_s + half);
  ImuKinematics k;
  const Eigen::AngleAxisd delta(before.rotation().conjugate() * after.rotation());
  k.angular_velocity_rad_s = delta.axis() * delta.angle() / interval_s;
  const Eigen::Vector3d a_world = (velocity_at(T_world_imu, t_s + half) - velocity_at(T_world_imu, t_s - half)) / interval_s;
  k.specific_force_m_s2 = now.rotation().conjugate() * (a_world + Eigen::Vector3d(0.0, 0.0, gravity_m_s2));
  return k;
}

}  // namespace cairn::sim
