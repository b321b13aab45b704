#include <gtest/gtest.h>

#include "cairn/drivers/transport/socket_timestamp.h"

namespace cairn::drivers {
namespace {

TEST(RealtimeStampToMonotonic, KeepsThePacketAgeOnTheMonotonicClock) {
  const Time stamp = realtime_now() - Duration::milliseconds(5);
  const Time mono_before = monotonic_now();
  const auto converted = realtime_stamp_to_monotonic(stamp);
  const Time mono_after = monotonic_now();
  ASSERT_TRUE(converted.has_value());
  // age 5 ms (plus the time between the two realtime reads) before the conversion instant
  EXPECT_LE(*converted, mono_after - Duration::milliseconds(5) + Duration::microseconds(200));
  EXPECT_GE(*converted, mono_before - Duration::milliseconds(5) - Duration::milliseconds(2));
}

TEST(RealtimeStampToMonotonic, RejectsStampsFromTheFuture) {
  EXPECT_EQ(realtime_stamp_to_monotonic(realtime_now() + Duration::milliseconds(50)), std::nullopt);
}

TEST(RealtimeStampToMonotonic, ClampsSubMillisecondFutureToNow) {
  // Clock-read jitter can put a fresh stamp a hair after "now"; that is not a clock step.
  const Time before = monotonic_now();
  const auto converted = realtime_stamp_to_monotonic(realtime_now() + Duration::microseconds(100));
  ASSERT_TRUE(converted.has_value());
  EXPECT_GE(*converted, before);
  EXPECT_LE(*converted, monotonic_now());
}

TEST(RealtimeStampToMonotonic, RejectsStampsOlderThanThePlausibleAge) {
  EXPECT_EQ(realtime_stamp_to_monotonic(realtime_now() - kMaxPlausibleSocketAge - Duration::seconds(1.0)),
            std::nullopt);
  EXPECT_TRUE(realtime_stamp_to_monotonic(realtime_now() - Duration::seconds(1.0)).has_value());
}

}  // namespace
}  // namespace cairn::drivers
