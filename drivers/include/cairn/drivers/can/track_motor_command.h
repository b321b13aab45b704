#pragma once
// The motor-command path of a tracked robot: a body-twist setpoint (from teleop or autonomy) becomes
// left/right track speeds (skid-steer inverse kinematics, saturated per track while keeping the turn
// radius), rate limited by an acceleration limit, with two safety overrides that are never rate
// limited — stopping must not wait for a ramp; the motor controllers' own quick-stop deceleration
// applies:
//  * dead-man: no setpoint for deadman_timeout → zero;
//  * e-stop: while set_estop(true) is in effect, every step() returns zero. Because step() runs once
//    per control cycle and reads the flag each time, an e-stop forces zero within one control cycle.
//    After release the tracks stay at zero until a setpoint newer than the release arrives.
// Pure logic with injected time: no clocks, no sockets. set_estop() may be called from another thread
// (an atomic flag, e.g. a GPIO edge handler); everything else from the control thread.

#include <atomic>
#include <cstdint>

#include "cairn/core/time.h"
#include "cairn/drivers/can/skid_steer_kinematics.h"

namespace cairn::drivers {

struct MotorCommandOptions {
  SkidSteerOptions kinematics;
  double max_track_speed_m_s = 1.0;             // |track speed| limit (> 0)
  double max_track_acceleration_m_s2 = 2.0;     // |d track speed / dt| limit while tracking (> 0)
  Duration deadman_timeout = Duration::milliseconds(250);  // setpoint age that forces zero (> 0)
};

enum class MotorCommandReason : std::uint8_t {
  kTracking,    // following the setpoint (possibly still ramping)
  kNoSetpoint,  // no setpoint since start (or since the e-stop was released)
  kDeadman,     // the last setpoint is older than deadman_timeout
  kEstop,       // e-stop active
};

const char* to_string(MotorCommandReason reason);

struct MotorCommand {
  Time time;
  TrackSpeeds tracks;  // what to send now
  MotorCommandReason reason = MotorCommandReason::kNoSetpoint;
  bool saturated = false;  // the setpoint exceeded max_track_speed_m_s and was scaled down
};

class MotorCommandLimiter {
 public:
  // Throws std::invalid_argument for non-positive limits/timeout or invalid kinematics.
  MotorCommandLimiter(const MotorCommandOptions& options, Time start);

  void set_setpoint(BodyTwist twist, Time now);
  void set_estop(bool active);
  bool estop_active() const { return estop_.load(std::memory_order_acquire); }

  // One control cycle at `now`: the track speeds to send.
  MotorCommand step(Time now);

 private:
  MotorCommandOptions options_;
  std::atomic<bool> estop_{false};
  std::atomic<bool> estop_pulse_{false};  // latched by set_estop(true): a press shorter than a cycle still stops
  bool estop_seen_ = false;  // step() observed the e-stop; needs a newer setpoint after release
  bool have_setpoint_ = false;
  BodyTwist setpoint_;
  Time setpoint_time_;
  TrackSpeeds output_;
  Time last_step_;
};

}  // namespace cairn::drivers
