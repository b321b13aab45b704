#pragma once
// A sensor's pose on the robot from its profile source: fixed (`mount`), or on a spinning actuator
// (`actuated_mount`, config/README.md): at actuator angle θ the pose is
// T_base_actuator · Rz(θ) · T_base_actuator⁻¹ · T_base_sensor, with θ(t) = phase + 2π · rate · t.

#include "cairn/core/transform.h"
#include "cairn/daemon/profile.h"

namespace cairn::sim {

class MountModel {
 public:
  MountModel(const daemon::SourceOptions& source, double phase_deg = 0.0);

  bool actuated() const { return actuated_; }
  double rate_hz() const { return rate_hz_; }
  // Actuator angle (rad, not wrapped) at simulated time t_s.
  double angle_rad(double t_s) const;
  Rigid3d T_base_sensor(double t_s) const;

 private:
  bool actuated_ = false;
  double rate_hz_ = 0.0;
  double phase_rad_ = 0.0;
  Rigid3d T_base_sensor_;
  Rigid3d T_base_actuator_;
  Rigid3d T_actuator_sensor_;  // T_base_actuator⁻¹ · T_base_sensor
};

}  // namespace cairn::sim
