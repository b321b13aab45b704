#pragma once
// Test helper: a known rigid-body motion and the IMU and track readings it produces.
// The motion is given by the body angular rate ω(t) and the body-frame velocity u(t) (and its rate);
// rotation and position are integrated numerically on a fine grid (midpoint rotation, trapezoidal
// position), which is the "ground truth" the estimators are compared with.
// Specific force in the body frame: f = ω × u + u̇ - R^T g.

#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/estimation/so3.h"

namespace cairn::estimation::testing {

struct BodyMotion {
  std::function<Eigen::Vector3d(double)> angular_velocity_rad_s;  // body frame
  std::function<Eigen::Vector3d(double)> velocity_m_s;            // body frame
  std::function<Eigen::Vector3d(double)> velocity_rate_m_s2;      // d/dt of velocity_m_s (body frame)
};

struct TrueState {
  Eigen::Quaterniond rotation;  // R_world_body
  Eigen::Vector3d position;
  Eigen::Vector3d velocity;     // world frame
};

class SyntheticTrajectory {
 public:
  SyntheticTrajectory(BodyMotion motion, double duration_s, double step_s = 1e-4,
                      const Eigen::Quaterniond& initial_rotation = Eigen::Quaterniond::Identity(),
                      const Eigen::Vector3d& gravity = Eigen::Vector3d(0.0, 0.0, -9.80665))
      : motion_(std::move(motion)), step_s_(step_s), gravity_(gravity) {
    const std::size_t n = static_cast<std::size_t>(duration_s / step_s) + 1;
    states_.reserve(n);
    TrueState s{initial_rotation, Eigen::Vector3d::Zero(), initial_rotation * motion_.velocity_m_s(0.0)};
    states_.push_back(s);
    for (std::size_t k = 1; k < n; ++k) {
      const double t0 = static_cast<double>(k - 1) * step_s;
      const Eigen::Vector3d omega = motion_.angular_velocity_rad_s(t0 + 0.5 * step_s);
      const Eigen::Quaterniond next =
          (s.rotation * so3::exp_quaternion(Eigen::Vector3d(omega * step_s))).normalized();
      const Eigen::Vector3d v_next = next * motion_.velocity_m_s(t0 + step_s);
      s.position += 0.5 * step_s * (s.velocity + v_next);
      s.rotation = next;
      s.velocity = v_next;
      states_.push_back(s);
    }
  }

  // State at a multiple of the grid step (times are rounded to the grid).
  const TrueState& state(double t) const { return states_.at(index(t)); }
  Eigen::Vector3d gyro(double t) const { return motion_.angular_velocity_rad_s(grid_time(t)); }
  Eigen::Vector3d accel(double t) const {
    const double tg = grid_time(t);
    const Eigen::Vector3d u = motion_.velocity_m_s(tg);
    return motion_.angular_velocity_rad_s(tg).cross(u) + motion_.velocity_rate_m_s2(tg) -
           (state(tg).rotation.conjugate() * gravity_);
  }
  const Eigen::Vector3d& gravity() const { return gravity_; }
  double duration_s() const { return static_cast<double>(states_.size() - 1) * step_s_; }

 private:
  std::size_t index(double t) const { return static_cast<std::size_t>(t / step_s_ + 0.5); }
  double grid_time(double t) const { return static_cast<double>(index(t)) * step_s_; }

  BodyMotion motion_;
  double step_s_;
  Eigen::Vector3d gravity_;
  std::vector<TrueState> states_;
};

// Sinusoidal motion in all six degrees of freedom (rates of about 1 rad/s and 1 m/s).
inline BodyMotion sinusoidal_motion() {
  constexpr double kTwoPi = 6.283185307179586;
  BodyMotion m;
  m.angular_velocity_rad_s = [](double t) {
    return Eigen::Vector3d(0.5 * std::sin(kTwoPi * 0.7 * t), 0.3 * std::cos(kTwoPi * 1.1 * t),
                           0.8 * std::sin(kTwoPi * 0.5 * t + 0.3));
  };
  m.velocity_m_s = [](double t) {
    return Eigen::Vector3d(1.0 + 0.5 * std::sin(kTwoPi * 0.4 * t), 0.3 * std::sin(kTwoPi * 0.9 * t),
                           0.2 * std::cos(kTwoPi * 1.3 * t));
  };
  m.velocity_rate_m_s2 = [](double t) {
    return Eigen::Vector3d(0.5 * kTwoPi * 0.4 * std::cos(kTwoPi * 0.4 * t),
                           0.3 * kTwoPi * 0.9 * std::cos(kTwoPi * 0.9 * t),
                           -0.2 * kTwoPi * 1.3 * std::sin(kTwoPi * 1.3 * t));
  };
  return m;
}

}  // namespace cairn::estimation::testing
