#pragma once
// Predicts when a periodic producer (an IMU-rate odometry stage) will hand over its next value, so a
// consumer thread can be awake and polling at that moment instead of paying a futex wake-up (tens of
// microseconds on a VM) on every hand-over. It only predicts while the recent arrivals were regular:
// after warm_up intervals inside [min_period, max_period] whose mean deviation from the period is at
// most max_relative_jitter of it. An interval outside the range (a pause, a burst) starts the warm-up
// again. The prediction follows the producer's schedule rather than its latest arrival: an early
// arrival resets the phase, a late one (the producer woke late) moves it only a little. Missed arrivals
// are tolerated: the prediction rolls on by whole periods, at most
// max_missed_periods of them, then stops until the producer is heard again (so a producer that went
// quiet costs its consumer no further polling).
// Not thread-safe: one consumer thread records and asks.

#include <cstddef>
#include <optional>

#include "cairn/core/time.h"

namespace cairn {

struct PeriodicArrivalPredictorOptions {
  Duration min_period = Duration::microseconds(500);  // faster than 2 kHz is not worth predicting
  Duration max_period = Duration::milliseconds(100);
  double max_relative_jitter = 0.1;
  std::size_t warm_up = 8;
  std::size_t max_missed_periods = 3;
};

class PeriodicArrivalPredictor {
 public:
  explicit PeriodicArrivalPredictor(const PeriodicArrivalPredictorOptions& options = {});

  // The producer's hand-over time of a value (its own clock reading, not the consumer's wake-up).
  void record(Time arrival);

  // The first predicted arrival at or after now - grace; nullopt while the arrivals are not regular or
  // more than max_missed_periods were missed.
  std::optional<Time> next_arrival(Time now, Duration grace) const;

  bool periodic() const;
  Duration period() const { return Duration::nanoseconds(static_cast<std::int64_t>(period_ns_)); }

 private:
  PeriodicArrivalPredictorOptions options_;
  std::optional<Time> last_;
  std::optional<Time> phase_;  // the schedule's time of the latest arrival (see record())
  double period_ns_ = 0.0;
  double deviation_ns_ = 0.0;
  std::size_t regular_intervals_ = 0;
};

}  // namespace cairn
