#pragma once
// Velodyne packet timestamp (µs past the top of the hour) → absolute Time (protocols.md §0, §1.8).
//
// kTopOfHourFromHost: the sensor is GPS/PPS-synchronised, so its counter is UTC µs past the hour;
// the hour comes from a host clock in the same epoch (CLOCK_REALTIME / capture time), choosing the
// hour that puts the result within ±30 min of the host time.
// kMonotonicUnwrap: free-running counter; the first packet anchors sensor time to the host time
// (any epoch, e.g. CLOCK_MONOTONIC) and later packets advance by the unwrapped counter, counting an
// hour each time it steps back by more than 30 min. A packet reordered across the wrap maps to the
// previous hour. Drift between the clocks is not corrected here.
// Not thread-safe (holds the unwrap state); one instance per sensor.

#include <cstdint>

#include "cairn/core/time.h"

namespace cairn::drivers {

// The §1.8 rule as a pure function.
Time velodyne_time_from_top_of_hour(std::uint32_t us_past_hour, Time host_time);

class VelodyneTimeReconstructor {
 public:
  enum class Mode : std::uint8_t { kTopOfHourFromHost, kMonotonicUnwrap };

  explicit VelodyneTimeReconstructor(Mode mode) : mode_(mode) {}

  Time reconstruct(std::uint32_t us_past_hour, Time host_time);
  void reset() { anchored_ = false; hours_ = 0; }
  Mode mode() const { return mode_; }
  std::int64_t hour_wraps() const { return hours_; }

 private:
  Mode mode_;
  bool anchored_ = false;
  Time anchor_;                   // host time corresponding to counter value 0 of hour 0
  std::uint32_t previous_us_ = 0;
  std::int64_t hours_ = 0;
};

}  // namespace cairn::drivers
