#include "cairn/sim/mount_model.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cairn::sim {

MountModel::MountModel(const daemon::SourceOptions& source, double phase_deg, ActuatorSpeedVariation variation)
    : variation_(variation), T_base_sensor_(source.T_base_sensor) {
  if (!(variation.amplitude >= 0.0 && variation.amplitude < 0.5) || !(variation.period_s > 0.0)) {
    throw std::invalid_argument("actuator speed variation: amplitude must be in [0, 0.5) and period_s > 0");
  }
  if (source.actuated_mount) {
    actuated_ = true;
    rate_hz_ = source.actuated_mount->nominal_rate_hz;
    phase_rad_ = phase_deg * std::numbers::pi / 180.0;
    T_base_actuator_ = source.actuated_mount->T_base_actuator;
    T_actuator_sensor_ = T_base_actuator_.inverse() * T_base_sensor_;
  }
}

double MountModel::angle_rad(double t_s) const {
  if (!actuated_) return 0.0;
  const double uniform = phase_rad_ + 2.0 * std::numbers::pi * rate_hz_ * t_s;
  if (variation_.amplitude == 0.0) return uniform;  // bit-identical to the recordings made before variations
  const double w = 2.0 * std::numbers::pi / variation_.period_s;
  return uniform + rate_hz_ * variation_.amplitude * variation_.period_s * (1.0 - std::cos(w * t_s));
}

double MountModel::rate_rad_s(double t_s) const {
  if (!actuated_) return 0.0;
  const double w = 2.0 * std::numbers::pi / variation_.period_s;
  return 2.0 * std::numbers::pi * rate_hz_ * (1.0 + variation_.amplitude * std::sin(w * t_s));
}

double MountModel::time_at_angle(double angle) const {
  if (!actuated_) throw std::logic_error("time_at_angle on a fixed mount");
  // Newton on the strictly increasing θ(t) (ω ≥ (1 − A)·2π·rate > 0), from the constant-speed guess.
  double t = (angle - phase_rad_) / (2.0 * std::numbers::pi * rate_hz_);
  for (int i = 0; i < 50; ++i) {
    const double step = (angle_rad(t) - angle) / rate_rad_s(t);
    t -= step;
    if (std::abs(step) < 1e-12) break;
  }
  return t;
}

Rigid3d MountModel::T_base_sensor(double t_s) const {
  if (!actuated_) return T_base_sensor_;
  return T_base_actuator_ * Rigid3d::rotation_about_z(angle_rad(t_s)) * T_actuator_sensor_;
}

}  // namespace cairn::sim
