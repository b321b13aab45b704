#pragma once
// A sensor's pose on the robot from its profile source: fixed (`mount`), or on a spinning actuator
// (`actuated_mount`, config/README.md): at actuator angle θ the pose is
// T_base_actuator · Rz(θ) · T_base_actuator⁻¹ · T_base_sensor, with θ(t) = phase + 2π · rate · t, or,
// with a speed variation of relative amplitude A and period P (a real actuator's motor controller
// never holds the speed exactly), ω(t) = 2π · rate · (1 + A · sin(2π t / P)), i.e.
// θ(t) = phase + 2π · rate · t + rate · A · P · (1 − cos(2π t / P)). A = 0 is exactly the first form.

#include "cairn/core/transform.h"
#include "cairn/daemon/profile.h"

namespace cairn::sim {

struct ActuatorSpeedVariation {
  double amplitude = 0.0;  // relative, in [0, 0.5): 0.02 is ±2 %
  double period_s = 4.0;   // > 0
};

class MountModel {
 public:
  MountModel(const daemon::SourceOptions& source, double phase_deg = 0.0, ActuatorSpeedVariation variation = {});

  bool actuated() const { return actuated_; }
  double rate_hz() const { return rate_hz_; }
  // Actuator angle (rad, not wrapped) at simulated time t_s.
  double angle_rad(double t_s) const;
  // Actuator angular speed (rad/s) at t_s; 0 for a fixed mount.
  double rate_rad_s(double t_s) const;
  // The time t_s at which angle_rad(t_s) == angle (θ is strictly increasing); actuated mounts only.
  double time_at_angle(double angle) const;
  Rigid3d T_base_sensor(double t_s) const;

 private:
  bool actuated_ = false;
  double rate_hz_ = 0.0;
  double phase_rad_ = 0.0;
  ActuatorSpeedVariation variation_;
  Rigid3d T_base_sensor_;
  Rigid3d T_base_actuator_;
  Rigid3d T_actuator_sensor_;  // T_base_actuator⁻¹ · T_base_sensor
};

}  // namespace cairn::sim
