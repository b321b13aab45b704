#include "cairn/drivers/can/track_motor_command.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cairn::drivers {
namespace {

double approach(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

}  // namespace

const char* to_string(MotorCommandReason reason) {
  switch (reason) {
    case MotorCommandReason::kTracking: return "tracking";
    case MotorCommandReason::kNoSetpoint: return "no-setpoint";
    case MotorCommandReason::kDeadman: return "deadman";
    case MotorCommandReason::kEstop: return "estop";
  }
  return "estop";
}

MotorCommandLimiter::MotorCommandLimiter(const MotorCommandOptions& options, Time start)
    : options_(options), last_step_(start) {
  validate(options_.kinematics);
  if (!(options_.max_track_speed_m_s > 0.0) || !std::isfinite(options_.max_track_speed_m_s)) {
    throw std::invalid_argument("max_track_speed_m_s must be positive");
  }
  if (!(options_.max_track_acceleration_m_s2 > 0.0) || !std::isfinite(options_.max_track_acceleration_m_s2)) {
    throw std::invalid_argument("max_track_acceleration_m_s2 must be positive");
  }
  if (options_.deadman_timeout <= Duration()) throw std::invalid_argument("deadman_timeout must be positive");
}

void MotorCommandLimiter::set_setpoint(BodyTwist twist, Time now) {
  if (!std::isfinite(twist.linear_m_s) || !std::isfinite(twist.angular_rad_s)) return;  // never act on NaN
  setpoint_ = twist;
  setpoint_time_ = now;
  have_setpoint_ = true;
}

void MotorCommandLimiter::set_estop(bool active) {
  if (active) estop_pulse_.store(true, std::memory_order_release);
  estop_.store(active, std::memory_order_release);
}

MotorCommand MotorCommandLimiter::step(Time now) {
  MotorCommand command;
  command.time = now;
  const Duration dt = now - last_step_;
  last_step_ = now;

  const bool pulse = estop_pulse_.exchange(false, std::memory_order_acq_rel);
  if (estop_.load(std::memory_order_acquire) || pulse) {
    estop_seen_ = true;
    output_ = {};
    command.reason = MotorCommandReason::kEstop;
    return command;
  }
  if (estop_seen_) {
    estop_seen_ = false;
    have_setpoint_ = false;  // only a setpoint given after the release moves the robot again
  }
  if (!have_setpoint_) {
    output_ = {};
    command.reason = MotorCommandReason::kNoSetpoint;
    return command;
  }
  if (now - setpoint_time_ > options_.deadman_timeout) {
    output_ = {};
    command.reason = MotorCommandReason::kDeadman;
    return command;
  }
  TrackSpeeds target = tracks_from_body_twist(options_.kinematics, setpoint_);
  const double largest = std::max(std::abs(target.left_m_s), std::abs(target.right_m_s));
  if (largest > options_.max_track_speed_m_s) {
    const double k = options_.max_track_speed_m_s / largest;  // same ratio → same turn radius
    target.left_m_s *= k;
    target.right_m_s *= k;
    command.saturated = true;
  }
  const double max_step = options_.max_track_acceleration_m_s2 * std::max(0.0, dt.to_seconds());
  output_.left_m_s = approach(output_.left_m_s, target.left_m_s, max_step);
  output_.right_m_s = approach(output_.right_m_s, target.right_m_s, max_step);
  command.tracks = output_;
  command.reason = MotorCommandReason::kTracking;
  return command;
}

}  // namespace cairn::drivers
