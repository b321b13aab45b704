#include "cairn/core/latency_histogram.h"

#include <bit>
#include <cmath>

namespace cairn {

int LatencyHistogram::bucket_of(std::int64_t ns) {
  const std::int64_t us = ns / 1000;
  if (us < 1) return 0;
  const auto u = static_cast<std::uint64_t>(us);
  const int octave = static_cast<int>(std::bit_width(u)) - 1;  // floor(log2(us))
  if (octave >= kOctaves) return kBucketCount - 1;
  // Sub-bucket from the two bits below the leading one.
  const int sub = octave >= 2 ? static_cast<int>((u >> (octave - 2)) & 0x3)
                              : static_cast<int>((u << (2 - octave)) & 0x3);
  return 1 + octave * kBucketsPerOctave + sub;
}

Duration LatencyHistogram::bucket_upper_bound(int i) {
  if (i <= 0) return Duration::microseconds(1);
  const int octave = (i - 1) / kBucketsPerOctave;
  const int sub = (i - 1) % kBucketsPerOctave;
  const double us = std::ldexp(1.0 + (sub + 1) / 4.0, octave);
  return Duration::nanoseconds(static_cast<std::int64_t>(us * 1000.0));
}

void LatencyHistogram::record(Duration latency) {
  const std::int64_t ns = latency.ns() < 0 ? 0 : latency.ns();
  buckets_[static_cast<std::size_t>(bucket_of(ns))].fetch_add(1, std::memory_order_relaxed);
  std::int64_t prev = max_ns_.load(std::memory_order_relaxed);
  while (ns > prev && !max_ns_.compare_exchange_weak(prev, ns, std::memory_order_relaxed)) {
  }
}

std::uint64_t LatencyHistogram::count() const {
  std::uint64_t n = 0;
  for (const auto& b : buckets_) n += b.load(std::memory_order_relaxed);
  return n;
}

Duration LatencyHistogram::quantile(double q) const {
  std::array<std::uint64_t, kBucketCount> snapshot{};
  std::uint64_t total = 0;
  for (int i = 0; i < kBucketCount; ++i) {
    snapshot[static_cast<std::size_t>(i)] = buckets_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
    total += snapshot[static_cast<std::size_t>(i)];
  }
  if (total == 0) return Duration{};
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBucketCount; ++i) {
    seen += snapshot[static_cast<std::size_t>(i)];
    if (seen >= rank && seen > 0) {
      const Duration upper = bucket_upper_bound(i);
      return upper < max() ? upper : max();
    }
  }
  return max();
}

void LatencyHistogram::reset() {
  for (auto& b : buckets_) b.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
}

}  // namespace cairn
