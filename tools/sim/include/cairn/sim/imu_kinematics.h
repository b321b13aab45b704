#pragma once
// What an IMU mounted on a simulated body measures at one sample: the mean angular rate and the mean
// specific force over the sample interval [t - T/2, t + T/2], from the body's pose function.
//
// Means, not point values: summed over consecutive samples they telescope to the exact change of
// attitude and velocity, as the delta-angle / delta-velocity integration inside a real IMU gives. A
// point second difference misses up to a quarter of an abrupt change of velocity (a track dropping
// onto a ramp) that falls between two samples, and the estimator then integrates a motion that never
// happened.
//
// The pose function is asked for times within T/2 + 0.1 ms of t.

#include <functional>

#include <Eigen/Core>

#include "cairn/core/transform.h"

namespace cairn::sim {

struct ImuKinematics {
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // IMU axes
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();     // IMU axes, gravity included
};

// `T_world_imu(t)`: the IMU's pose at time t (s), world z up; interval_s > 0 (1 / rate).
ImuKinematics mean_imu_kinematics(const std::function<Rigid3d(double)>& T_world_imu, double t_s, double interval_s,
                                  double gravity_m_s2);

}  // namespace cairn::sim
