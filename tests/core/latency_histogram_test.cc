#include "cairn/core/latency_histogram.h"

#include <gtest/gtest.h>

namespace cairn {
namespace {

TEST(LatencyHistogram, QuantilesAreWithinOneBucketOfTheTruth) {
  LatencyHistogram h;
  for (int us = 1; us <= 1000; ++us) h.record(Duration::microseconds(us));
  EXPECT_EQ(h.count(), 1000u);
  const double p50 = h.quantile(0.5).to_seconds() * 1e6;
  const double p99 = h.quantile(0.99).to_seconds() * 1e6;
  EXPECT_GE(p50, 500.0);
  EXPECT_LE(p50, 500.0 * 1.25);
  EXPECT_GE(p99, 990.0);
  EXPECT_LE(p99, 1000.0);  // clamped to the maximum seen
  EXPECT_EQ(h.max(), Duration::microseconds(1000));
}

TEST(LatencyHistogram, EmptyHistogramReportsZero) {
  LatencyHistogram h;
  EXPECT_EQ(h.quantile(0.99), Duration{});
}

TEST(LatencyHistogram, BucketBoundsIncreaseMonotonically) {
  for (int i = 1; i < LatencyHistogram::kBucketCount; ++i) {
    EXPECT_GT(LatencyHistogram::bucket_upper_bound(i), LatencyHistogram::bucket_upper_bound(i - 1)) << i;
  }
}

}  // namespace
}  // namespace cairn
