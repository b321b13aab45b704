#include "cairn/sim/mount_model.h"

#include <numbers>

namespace cairn::sim {

MountModel::MountModel(const daemon::SourceOptions& source, double phase_deg)
    : T_base_sensor_(source.T_base_sensor) {
  if (source.actuated_mount) {
    actuated_ = true;
    rate_hz_ = source.actuated_mount->nominal_rate_hz;
    phase_rad_ = phase_deg * std::numbers::pi / 180.0;
    T_base_actuator_ = source.actuated_mount->T_base_actuator;
    T_actuator_sensor_ = T_base_actuator_.inverse() * T_base_sensor_;
  }
}

double MountModel::angle_rad(double t_s) const {
  return actuated_ ? phase_rad_ + 2.0 * std::numbers::pi * rate_hz_ * t_s : 0.0;
}

Rigid3d MountModel::T_base_sensor(double t_s) const {
  if (!actuated_) return T_base_sensor_;
  return T_base_actuator_ * Rigid3d::rotation_about_z(angle_rad(t_s)) * T_actuator_sensor_;
}

}  // namespace cairn::sim
