#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace cairn::drivers {

ActuatedSweepAssembler::ActuatedSweepAssembler(ActuatedSweepAssemblerOptions options) : options_(std::move(options)) {
  if (options_.sweep_turns != 0.5 && options_.sweep_turns != 1.0) {
    throw std::invalid_argument("ActuatedSweepAssembler: sweep_turns must be 0.5 or 1, got " +
                                std::to_string(options_.sweep_turns));
  }
  actuator_from_base_ = options_.base_from_actuator.inverse();
  actuator_from_sensor_at_zero_ = actuator_from_base_ * options_.base_from_sensor_at_zero;
  actuator_rotation_ = actuator_from_sensor_at_zero_.rotation().toRotationMatrix();
  actuator_translation_ = actuator_from_sensor_at_zero_.translation();
  base_rotation_ = options_.base_from_actuator.rotation().toRotationMatrix();
  base_translation_ = options_.base_from_actuator.translation();
  current_.reserve(options_.capacity_points);
  emitting_.reserve(options_.capacity_points);
  current_.frame_id = emitting_.frame_id = options_.frame_id;
  pending_.reserve(1 << 20);
}

Rigid3d ActuatedSweepAssembler::base_from_sensor(const Rigid3d& base_from_actuator,
                                                 const Rigid3d& base_from_sensor_at_zero, double angle_rad) {
  return base_from_actuator * Rigid3d::rotation_about_z(angle_rad) * base_from_actuator.inverse() *
         base_from_sensor_at_zero;
}

void ActuatedSweepAssembler::add_packet(Time packet_time, std::span<const VelodynePoint> points,
                                        const ActuatorAngleModel& angles, const SweepCallback& on_sweep) {
  for (const VelodynePoint& p : points) {
    const Time t = packet_time + Duration::nanoseconds(p.time_offset_ns);
    pending_.push_back({t, Eigen::Vector3f(p.x, p.y, p.z), p.intensity, p.ring});
    if (t > newest_) newest_ = t;
  }
  drain(angles, false, on_sweep);
}

void ActuatedSweepAssembler::update(const ActuatorAngleModel& angles, const SweepCallback& on_sweep) {
  drain(angles, false, on_sweep);
}

void ActuatedSweepAssembler::flush(const ActuatorAngleModel& angles, const SweepCallback& on_sweep) {
  drain(angles, true, on_sweep);
  if (!current_.empty()) emit(on_sweep, true);
}

void ActuatedSweepAssembler::drain(const ActuatorAngleModel& angles, bool force, const SweepCallback& on_sweep) {
  const Time covered = angles.covered_until();
  while (head_ < pending_.size()) {
    const Pending& q = pending_[head_];
    const bool interpolated = q.t <= covered;
    if (!interpolated && !force && newest_ - q.t <= options_.max_latency) break;
    const std::optional<ActuatorAngle> angle = angles.angle_at(q.t);
    if (angle) {
      place(q, *angle, on_sweep);
    } else {
      ++dropped_without_angle_;
    }
    ++head_;
  }
  if (!force) emit_if_complete(angles, covered, on_sweep);
  if (head_ == pending_.size()) {
    pending_.clear();
    head_ = 0;
  } else if (head_ > 4096 && head_ * 2 > pending_.size()) {
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
}

void ActuatedSweepAssembler::emit_if_complete(const ActuatorAngleModel& angles, Time covered,
                                              const SweepCallback& on_sweep) {
  if (current_.empty()) return;
  // Every point up to `known` has arrived (points come in time order) and been placed (the angle model
  // covers it). If θ(known) is already past the current sweep's angle range, no point of that sweep can
  // still come: hand it over now instead of waiting for the first point placed in the next sweep, which
  // only happens after the next index pulse (a whole turn later) or never at the end of a stream.
  const Time known = std::min(covered, newest_);
  // Points placed with an extrapolated angle (max_latency) can be ahead of the angle model: θ(known)
  // then lies behind the current sweep, not past it.
  if (known < last_placed_) return;
  const std::optional<ActuatorAngle> angle = angles.angle_at(known);
  if (!angle || angle->extrapolated) return;
  const double span = 2.0 * std::numbers::pi * options_.sweep_turns;
  if (static_cast<std::int64_t>(std::floor(angle->angle_rad / span)) != stats_.sweep_index) emit(on_sweep, false);
}

void ActuatedSweepAssembler::place(const Pending& q, const ActuatorAngle& angle, const SweepCallback& on_sweep) {
  const double span = 2.0 * std::numbers::pi * options_.sweep_turns;
  const auto index = static_cast<std::int64_t>(std::floor(angle.angle_rad / span));
  if (!current_.empty() && index != stats_.sweep_index) emit(on_sweep, false);
  if (current_.empty()) {
    current_.frame_time = q.t;
    stats_ = {};
    stats_.sweep_index = index;
    stats_.first_angle_rad = angle.angle_rad;
  }
  // p_base = t_ba + R_ba · Rz(θ) · (R_as0 · p + t_as0), the transform chain of the header with the
  // constant parts precomputed.
  const Eigen::Vector3d a = actuator_rotation_ * q.p.cast<double>() + actuator_translation_;
  const double c = std::cos(angle.angle_rad), s = std::sin(angle.angle_rad);
  const Eigen::Vector3d spun(c * a.x() - s * a.y(), s * a.x() + c * a.y(), a.z());
  const Eigen::Vector3d p = base_rotation_ * spun + base_translation_;
  current_.push_back(p.cast<float>(), (q.t - current_.frame_time).ns(), q.intensity, q.ring);
  ++stats_.points;
  last_placed_ = q.t;
  if (angle.extrapolated) ++stats_.extrapolated_points;
  stats_.last_angle_rad = angle.angle_rad;
}

void ActuatedSweepAssembler::emit(const SweepCallback& on_sweep, bool partial) {
  std::swap(current_, emitting_);
  current_.clear();
  current_.frame_id = options_.frame_id;
  stats_.partial = partial;
  ++sweeps_emitted_;
  if (on_sweep) on_sweep(emitting_, stats_);
}

}  // namespace cairn::drivers
