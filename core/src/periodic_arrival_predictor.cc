#include "cairn/core/periodic_arrival_predictor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cairn {
namespace {
constexpr double kSmoothing = 1.0 / 8.0;  // exponential averages over the last ~8 intervals
}

PeriodicArrivalPredictor::PeriodicArrivalPredictor(const PeriodicArrivalPredictorOptions& options)
    : options_(options) {
  if (options.min_period.ns() <= 0 || options.max_period < options.min_period || options.warm_up == 0 ||
      !(options.max_relative_jitter > 0.0)) {
    throw std::invalid_argument("PeriodicArrivalPredictor: need 0 < min_period <= max_period, warm_up > 0, jitter > 0");
  }
}

void PeriodicArrivalPredictor::record(Time arrival) {
  if (last_) {
    const double interval = static_cast<double>((arrival - *last_).ns());
    if (interval < static_cast<double>(options_.min_period.ns()) ||
        interval > static_cast<double>(options_.max_period.ns())) {
      regular_intervals_ = 0;
    } else if (regular_intervals_ == 0) {
      period_ns_ = interval;
      deviation_ns_ = 0.0;
      regular_intervals_ = 1;
    } else {
      deviation_ns_ += kSmoothing * (std::abs(interval - period_ns_) - deviation_ns_);
      period_ns_ += kSmoothing * (interval - period_ns_);
      ++regular_intervals_;
    }
  }
  // Phase: a producer on a fixed schedule is never early, only late by its own wake-up delay, so an
  // early arrival moves the phase to it at once and a late one only by a fraction of the lateness. The
  // phase follows the schedule, not the last (possibly late) arrival.
  if (regular_intervals_ <= 1) {
    phase_ = arrival;
  } else {
    const double since = static_cast<double>((arrival - *phase_).ns());
    const double periods = std::max(1.0, std::round(since / period_ns_));  // a missed arrival: two periods
    const Time expected = *phase_ + Duration::nanoseconds(std::llround(periods * period_ns_));
    const double late = static_cast<double>((arrival - expected).ns());
    phase_ = late <= 0.0 ? arrival : expected + Duration::nanoseconds(std::llround(kSmoothing * late));
  }
  last_ = arrival;
}

bool PeriodicArrivalPredictor::periodic() const {
  return regular_intervals_ >= options_.warm_up && deviation_ns_ <= options_.max_relative_jitter * period_ns_;
}

std::optional<Time> PeriodicArrivalPredictor::next_arrival(Time now, Duration grace) const {
  if (!phase_ || !periodic()) return std::nullopt;
  const double behind = static_cast<double>((now - grace - *phase_).ns());
  const double periods = behind <= 0.0 ? 1.0 : std::max(1.0, std::ceil(behind / period_ns_));
  if (periods > static_cast<double>(options_.max_missed_periods + 1)) return std::nullopt;
  return *phase_ + Duration::nanoseconds(static_cast<std::int64_t>(std::llround(periods * period_ns_)));
}

}  // namespace cairn
