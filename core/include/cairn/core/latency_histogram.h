#pragma once
// Lock-free latency histogram with logarithmic buckets (4 per octave from 1 µs to ~69 s), written by one
// stage thread and read by the health monitor. Percentiles are bucket-resolution (~19 % relative).

#include <array>
#include <atomic>
#include <cstdint>

#include "cairn/core/time.h"

namespace cairn {

class LatencyHistogram {
 public:
  static constexpr int kBucketsPerOctave = 4;
  static constexpr int kOctaves = 26;  // 2^26 µs ≈ 67 s
  static constexpr int kBucketCount = kBucketsPerOctave * kOctaves + 1;

  void record(Duration latency);
  // Quantile in [0, 1]; returns zero when empty. Safe to call concurrently with record().
  Duration quantile(double q) const;
  std::uint64_t count() const;
  Duration max() const { return Duration::nanoseconds(max_ns_.load(std::memory_order_relaxed)); }
  void reset();

  // Upper edge of bucket i (exposed for tests).
  static Duration bucket_upper_bound(int i);

 private:
  static int bucket_of(std::int64_t ns);
  std::array<std::atomic<std::uint64_t>, kBucketCount> buckets_{};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace cairn
