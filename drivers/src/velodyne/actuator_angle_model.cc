#include "cairn/drivers/velodyne/actuator_angle_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cairn::drivers {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

ActuatorAngleModel::ActuatorAngleModel(ActuatorAngleModelOptions options) : options_(options) {
  if (!(options_.nominal_rate_hz > 0.0) || !std::isfinite(options_.nominal_rate_hz)) {
    throw std::invalid_argument("ActuatorAngleModel: nominal_rate_hz must be > 0, got " +
                                std::to_string(options_.nominal_rate_hz));
  }
  if (options_.direction != 1.0 && options_.direction != -1.0) {
    throw std::invalid_argument("ActuatorAngleModel: direction must be +1 or -1");
  }
  period_s_ = 1.0 / options_.nominal_rate_hz;
}

void ActuatorAngleModel::push(Time t, double angle_rad) {
  knots_.push_back({t, angle_rad});
  while (knots_.size() > 2 && knots_.back().t - knots_.front().t > options_.history) knots_.pop_front();
}

Result<void> ActuatorAngleModel::add_index_pulse(Time t) {
  const double index = std::fmod(std::fmod(options_.index_angle_rad, kTwoPi) + kTwoPi, kTwoPi);
  if (knots_.empty()) {
    ++stats_.pulses_accepted;
    push(t, index);
    return {};
  }
  const Knot& last = knots_.back();
  if (t <= last.t) {
    ++stats_.pulses_rejected;
    return Error{"index pulse not after the previous one"};
  }
  const double dt = (t - last.t).to_seconds();
  const double turns = dt / period_s_;
  if (turns < options_.min_interval_fraction) {
    ++stats_.pulses_rejected;
    return Error{"index pulse " + std::to_string(dt) + " s after the previous one: bounce (period " +
                 std::to_string(period_s_) + " s)"};
  }
  const double n = std::max(1.0, std::round(turns));
  if (std::abs(turns - n) > options_.max_interval_deviation) {
    ++stats_.pulses_rejected;
    return Error{"index pulse interval " + std::to_string(dt) + " s is not a whole number of turns of " +
                 std::to_string(period_s_) + " s"};
  }
  ++stats_.pulses_accepted;
  stats_.missed_pulses += static_cast<std::uint64_t>(n) - 1;
  period_s_ = dt / n;
  push(t, last.angle_rad + options_.direction * kTwoPi * n);
  return {};
}

Result<void> ActuatorAngleModel::add_encoder_sample(Time t, double angle_rad) {
  if (!std::isfinite(angle_rad)) {
    ++stats_.encoder_rejected;
    return Error{"encoder angle is not finite"};
  }
  if (!knots_.empty() && t <= knots_.back().t) {
    ++stats_.encoder_rejected;
    return Error{"encoder sample not after the previous one"};
  }
  double unwrapped = angle_rad;
  if (have_encoder_ && !knots_.empty()) {
    double delta = std::remainder(angle_rad - last_encoder_raw_, kTwoPi);  // (−π, π]
    unwrapped = knots_.back().angle_rad + delta;
    const double dt = (t - knots_.back().t).to_seconds();
    if (dt > 0 && std::abs(delta) > 0) period_s_ = std::clamp(kTwoPi * dt / std::abs(delta), 1e-3, 1e6);
  } else {
    unwrapped = std::fmod(std::fmod(angle_rad, kTwoPi) + kTwoPi, kTwoPi);
  }
  have_encoder_ = true;
  last_encoder_raw_ = angle_rad;
  ++stats_.encoder_samples;
  push(t, unwrapped);
  return {};
}

double ActuatorAngleModel::rate_rad_s() const {
  if (knots_.size() >= 2) {
    const Knot& a = knots_[knots_.size() - 2];
    const Knot& b = knots_.back();
    const double dt = (b.t - a.t).to_seconds();
    if (dt > 0) return (b.angle_rad - a.angle_rad) / dt;
  }
  return options_.direction * kTwoPi / period_s_;
}

std::optional<ActuatorAngle> ActuatorAngleModel::angle_at(Time t) const {
  if (knots_.empty()) return std::nullopt;
  const Knot& first = knots_.front();
  const Knot& last = knots_.back();
  if (t >= last.t) {
    if (t - last.t > options_.max_extrapolation) return std::nullopt;
    return ActuatorAngle{last.angle_rad + rate_rad_s() * (t - last.t).to_seconds(), t > last.t};
  }
  if (t < first.t) {
    if (knots_.size() < 2 || first.t - t > options_.max_extrapolation) return std::nullopt;
    const Knot& second = knots_[1];
    const double rate = (second.angle_rad - first.angle_rad) / (second.t - first.t).to_seconds();
    return ActuatorAngle{first.angle_rad - rate * (first.t - t).to_seconds(), true};
  }
  // first.t <= t < last.t: the knot pair around t.
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t, [](Time v, const Knot& k) { return v < k.t; });
  const Knot& b = *it;
  const Knot& a = *(it - 1);
  const double f = static_cast<double>((t - a.t).ns()) / static_cast<double>((b.t - a.t).ns());
  return ActuatorAngle{a.angle_rad + f * (b.angle_rad - a.angle_rad), false};
}

}  // namespace cairn::drivers
