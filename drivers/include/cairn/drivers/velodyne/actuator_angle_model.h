#pragma once
// Angle θ(t) of a continuously spinning lidar actuator (Asterix/Telemax tilted VLP-16), from either
//  - index pulses: one GPIO edge per turn, at θ = 0 (mod 2π) by the config convention (config/README.md:
//    `mount` is the sensor pose at the index pulse), or
//  - encoder samples: (time, angle) pairs, e.g. from CAN, wrapped or not.
// Both become knots (time, unwrapped angle); between knots θ is linear in time (constant speed),
// after the last knot it is extrapolated with the latest measured rate (or the nominal one), for at
// most `max_extrapolation`.
//
// Index pulses: the turns since the previous pulse are round(Δt / period), with `period` the latest
// accepted interval per turn (the nominal one at first). So a missed pulse (Δt ≈ 2 periods) still
// advances θ by 4π, and timing jitter of σ moves θ by only 2π·σ/period near a pulse. A pulse sooner
// than `min_interval_fraction` · period after the previous one is a bounce and is rejected, as is a
// pulse whose interval is more than `max_interval_deviation` (relative) off a whole number of turns,
// or a non-increasing time. The angle between knots follows the measured interval, so slow speed
// changes are absorbed pulse by pulse.
// Encoder samples: unwrapped by choosing the 2π multiple closest to the previous sample (the encoder
// must be sampled faster than half a turn per sample).
// Knots older than `history` behind the newest are dropped. Not thread-safe.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

struct ActuatorAngleModelOptions {
  double nominal_rate_hz = 0.5;             // turns per second (config actuated_mount.nominal_rate_hz); > 0
  double direction = 1.0;                   // +1: θ grows counter-clockwise about actuator z; −1: clockwise
  double index_angle_rad = 0.0;             // θ at an index pulse (mod 2π)
  double min_interval_fraction = 0.5;       // bounce rejection, fraction of the period
  double max_interval_deviation = 0.2;      // accepted |Δt/period − n| for n whole turns
  Duration max_extrapolation = Duration::seconds(2.5);  // past the last knot (covers one missed pulse at 0.5 Hz)
  Duration history = Duration::seconds(30);
};

struct ActuatorAngle {
  double angle_rad = 0.0;     // unwrapped (turns accumulate), θ(first knot) ∈ [0, 2π)
  bool extrapolated = false;  // beyond the last knot (or before the first)
};

struct ActuatorAngleStats {
  std::uint64_t pulses_accepted = 0;
  std::uint64_t pulses_rejected = 0;  // bounce, off-period or out-of-order
  std::uint64_t missed_pulses = 0;    // turns inferred without a pulse
  std::uint64_t encoder_samples = 0;
  std::uint64_t encoder_rejected = 0;  // non-increasing time or non-finite angle
};

class ActuatorAngleModel {
 public:
  // Throws std::invalid_argument for nominal_rate_hz <= 0 or |direction| != 1 (start-up path).
  explicit ActuatorAngleModel(ActuatorAngleModelOptions options = {});

  // Error (the pulse is ignored and counted) for a bounce, an off-period interval or a time not
  // after the previous pulse.
  Result<void> add_index_pulse(Time t);
  // `angle_rad` as measured (any 2π multiple). Error for a non-increasing time or a non-finite angle.
  Result<void> add_encoder_sample(Time t, double angle_rad);

  // θ(t); nullopt before any knot, when only one index pulse is known and t precedes it, or when t
  // is more than max_extrapolation away from the known knots.
  std::optional<ActuatorAngle> angle_at(Time t) const;
  // Time of the newest knot (θ is interpolated, not extrapolated, up to here); Time::min() if none.
  Time covered_until() const { return knots_.empty() ? Time::min() : knots_.back().t; }
  // Current turn period estimate (s).
  double period_s() const { return period_s_; }
  const ActuatorAngleStats& stats() const { return stats_; }
  const ActuatorAngleModelOptions& options() const { return options_; }

 private:
  struct Knot {
    Time t;
    double angle_rad;
  };
  void push(Time t, double angle_rad);
  double rate_rad_s() const;  // latest measured, signed

  ActuatorAngleModelOptions options_;
  std::deque<Knot> knots_;
  double period_s_;
  bool have_encoder_ = false;
  double last_encoder_raw_ = 0.0;
  ActuatorAngleStats stats_;
};

}  // namespace cairn::drivers
