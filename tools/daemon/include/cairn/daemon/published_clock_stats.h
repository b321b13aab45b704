#pragma once
// A decoder stage's DeviceClockModel figures: the stage thread stores them after each packet, the summary
// and health threads copy them out without stopping the stage (relaxed atomics: each figure is
// consistent on its own, not with the others).

#include <atomic>
#include <cstdint>

#include "cairn/core/device_clock_model.h"

namespace cairn::daemon {

class PublishedClockStats {
 public:
  void store(const DeviceClockModelStats& c) {
    offset_ns_.store(c.offset_ns, std::memory_order_relaxed);
    drift_ppm_.store(c.drift_ppm, std::memory_order_relaxed);
    resets_.store(c.resets, std::memory_order_relaxed);
    outliers_.store(c.outliers, std::memory_order_relaxed);
  }

  // Into a stage's stats struct, whose fields are named clock_offset_ns, clock_drift_ppm, clock_resets
  // and clock_outliers.
  template <typename StageStats>
  void copy_to(StageStats& s) const {
    s.clock_offset_ns = offset_ns_.load(std::memory_order_relaxed);
    s.clock_drift_ppm = drift_ppm_.load(std::memory_order_relaxed);
    s.clock_resets = resets_.load(std::memory_order_relaxed);
    s.clock_outliers = outliers_.load(std::memory_order_relaxed);
  }

 private:
  std::atomic<double> offset_ns_{0.0};
  std::atomic<double> drift_ppm_{0.0};
  std::atomic<std::uint64_t> resets_{0};
  std::atomic<std::uint64_t> outliers_{0};
};

}  // namespace cairn::daemon
