#pragma once
// Maps a device's own timestamps to host CLOCK_MONOTONIC (design brief, "Time"). Every sample pairs a
// device time d (already unwrapped by the decoder) with the host receive time r of the bytes that
// carried it; the model is
//     r = d + offset + drift · (d − d₀) + delay,   delay ≥ 0 (transport, buffering, scheduling).
// Because the delay is never negative, the line lies under every point (d, r − d): the estimate is the
// lower envelope, not a mean. Points are kept as per-bin minima (one per `bin_duration` of device time,
// the last `window_bins` bins); the line is the edge of the lower convex hull of those minima that
// spans their mean device time, which is the solution of "maximise the line subject to lying under
// every minimum" (the linear-programming clock-skew estimator). Before two bins exist the drift is 0
// and the offset the smallest r − d seen. The smallest delay itself is unobservable and is absorbed
// into the offset (host time = earliest possible arrival).
//
// Jumps: a sample more than `jump_threshold` above or below the line is an outlier (a late burst or a
// device clock step) and is not used; `jump_confirm_samples` consecutive outliers that agree among
// themselves (within jump_threshold) mean the device clock jumped or reset: the model re-initialises
// from them and counts a reset. A device time going backwards by more than jump_threshold counts as
// an outlier the same way. Counter wrap-around is the decoder's job (unwrap before calling).
//
// Cost: observe() is O(1) except when a bin closes or its minimum drops (O(window_bins) then); no
// allocation after construction. Not thread-safe: one model per device stream, on its decoder thread.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "cairn/core/time.h"

namespace cairn {

struct DeviceClockModelOptions {
  Duration bin_duration = Duration::milliseconds(500);  // device time covered by one minimum
  std::size_t window_bins = 60;                         // bins kept (window = bins × bin_duration)
  Duration jump_threshold = Duration::milliseconds(500);
  std::size_t jump_confirm_samples = 3;  // consecutive agreeing outliers that re-initialise the model
  double max_drift_ppm = 2000.0;         // hull slopes beyond this are rejected (drift kept at 0)
};

struct DeviceClockModelStats {
  std::uint64_t samples = 0;   // observe() calls
  std::uint64_t used = 0;      // samples that entered the estimate
  std::uint64_t outliers = 0;  // rejected as late or off the line (including those that confirmed a jump)
  std::uint64_t resets = 0;    // re-initialisations after a confirmed jump
  double offset_ns = 0.0;      // r − d at the newest sample's device time (minimum delay included)
  double drift_ppm = 0.0;      // host clock rate relative to the device's, minus 1, in ppm
  std::size_t bins = 0;        // minima in the window
};

class DeviceClockModel {
 public:
  // Throws std::invalid_argument for a non-positive bin duration, fewer than 2 bins, a non-positive
  // jump threshold or zero confirm samples (start-up path).
  explicit DeviceClockModel(DeviceClockModelOptions options = {});

  // Adds one (device time, host receive time) pair. Returns false when the sample was rejected as an
  // outlier (it may still have confirmed a jump; see stats().resets).
  bool observe(Time device_time, Time receive_time);

  // Host time of `device_time`; nullopt before the first sample.
  std::optional<Time> to_host(Time device_time) const;
  bool initialised() const { return initialised_; }
  DeviceClockModelStats stats() const;
  void reset();  // forgets every sample (counters are kept)

 private:
  struct Point {
    double x;  // device time − origin, s
    double y;  // (r − d) − y origin, ns
  };
  void clear_estimate();
  void start(Time device_time, Time receive_time);
  void add_point(Time device_time, Time receive_time);
  void refit();
  double line_at(double x) const { return intercept_ + slope_ * x; }
  double x_of(Time device_time) const;

  DeviceClockModelOptions options_;
  bool initialised_ = false;
  Time origin_device_;
  std::int64_t origin_offset_ns_ = 0;
  std::vector<Point> bins_;      // ring of closed bin minima, oldest first from head_
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::int64_t current_bin_ = 0;  // index of the open bin
  Point current_{0.0, 0.0};
  bool current_valid_ = false;
  std::vector<Point> scratch_;  // points in x order, hull
  std::vector<Point> hull_;
  double intercept_ = 0.0;  // ns, at x = 0
  double slope_ = 0.0;      // ns per s of device time (1 ppm = 1000)
  double last_x_ = 0.0;
  Time last_device_;
  std::vector<Time> candidate_device_;  // consecutive outliers (a possible jump)
  std::vector<Time> candidate_receive_;
  DeviceClockModelStats stats_;
};

}  // namespace cairn
