#include "cairn/core/device_clock_model.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace cairn {
namespace {

// A device clock d = (h − offset) / (1 + drift): host time h = d·(1 + drift) + offset; arrival = h + delay.
struct SyntheticDevice {
  double drift = 0.0;            // fraction (50e-6 = 50 ppm)
  std::int64_t offset_ns = 0;
  std::int64_t device_start_ns = 5'000'000'000;
  Time host_of(Time d) const {
    const double rel = static_cast<double>(d.ns() - device_start_ns);
    return Time::from_ns(device_start_ns + offset_ns + static_cast<std::int64_t>(std::llround(rel * (1.0 + drift))));
  }
};

TEST(DeviceClockModel, RecoversOffsetAndDriftUnderExponentialDelays) {
  SyntheticDevice device{.drift = 50e-6, .offset_ns = 123'456'789'000, .device_start_ns = 5'000'000'000};
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> delay_us(1.0 / 800.0);  // mean 0.8 ms, minimum 0
  DeviceClockModel model;
  for (int i = 0; i < 100 * 40; ++i) {  // 100 Hz for 40 s
    const Time d = Time::from_ns(device.device_start_ns + i * 10'000'000LL);
    const Time r = device.host_of(d) + Duration::nanoseconds(static_cast<std::int64_t>(delay_us(rng) * 1000.0));
    model.observe(d, r);
  }
  const DeviceClockModelStats s = model.stats();
  EXPECT_EQ(s.resets, 0U);
  EXPECT_NEAR(s.drift_ppm, 50.0, 1.0);
  // Mapping error at several device times within the recorded span.
  for (double t_s : {10.0, 25.0, 39.0}) {
    const Time d = Time::from_ns(device.device_start_ns + static_cast<std::int64_t>(t_s * 1e9));
    const auto host = model.to_host(d);
    ASSERT_TRUE(host.has_value());
    EXPECT_NEAR(static_cast<double>((*host - device.host_of(d)).ns()), 0.0, 30'000.0) << "at " << t_s << " s";
  }
}

TEST(DeviceClockModel, LateBurstsDoNotPullTheEstimate) {
  SyntheticDevice device{.drift = -20e-6, .offset_ns = -3'000'000'000, .device_start_ns = 1'000'000'000};
  DeviceClockModel model;
  for (int i = 0; i < 400 * 20; ++i) {  // 400 Hz for 20 s
    const Time d = Time::from_ns(device.device_start_ns + i * 2'500'000LL);
    // Mostly 100 µs, but every second a 200 ms USB stall delivers 80 samples late.
    const bool stalled = (i % 400) < 80;
    const Duration delay = stalled ? Duration::milliseconds(200) - Duration::microseconds(2500) * (i % 400)
                                   : Duration::microseconds(100);
    model.observe(d, device.host_of(d) + delay);
  }
  const Time d = Time::from_ns(device.device_start_ns + 15'000'000'000LL);
  const auto host = model.to_host(d);
  ASSERT_TRUE(host.has_value());
  EXPECT_NEAR(static_cast<double>((*host - device.host_of(d)).ns()), 100'000.0, 20'000.0);
  EXPECT_NEAR(model.stats().drift_ppm, -20.0, 2.0);
}

TEST(DeviceClockModel, ReinitialisesAfterADeviceClockReset) {
  DeviceClockModel model;
  const std::int64_t offset_ns = 777'000'000'000;
  for (int i = 0; i < 1000; ++i) {
    const Time d = Time::from_ns(50'000'000'000LL + i * 10'000'000LL);
    model.observe(d, d + Duration::nanoseconds(offset_ns + 200'000));
  }
  // The device reboots: its clock restarts at 0 while host time goes on.
  const Time host_at_reset = Time::from_ns(50'000'000'000LL + 1000 * 10'000'000LL + offset_ns);
  int rejected = 0;
  for (int i = 0; i < 500; ++i) {
    const Time d = Time::from_ns(i * 10'000'000LL);
    if (!model.observe(d, host_at_reset + Duration::nanoseconds(i * 10'000'000LL + 200'000))) ++rejected;
  }
  EXPECT_EQ(model.stats().resets, 1U);
  EXPECT_EQ(rejected, 3);  // the confirming samples
  const auto host = model.to_host(Time::from_ns(4'000'000'000LL));
  ASSERT_TRUE(host.has_value());
  EXPECT_NEAR(static_cast<double>((*host - (host_at_reset + Duration::seconds(4.0))).ns()), 200'000.0, 1000.0);
}

TEST(DeviceClockModel, SingleOutlierIsIgnoredWithoutReset) {
  DeviceClockModel model;
  for (int i = 0; i < 300; ++i) {
    const Time d = Time::from_ns(i * 10'000'000LL);
    Time r = d + Duration::seconds(10.0);
    if (i == 150) r = r + Duration::seconds(2.0);  // one sample stuck in a buffer for 2 s
    model.observe(d, r);
  }
  EXPECT_EQ(model.stats().resets, 0U);
  EXPECT_EQ(model.stats().outliers, 1U);
  EXPECT_EQ(model.to_host(Time::from_ns(1'000'000'000))->ns(), Time::from_seconds(11.0).ns());
}

TEST(DeviceClockModel, NoEstimateBeforeTheFirstSample) {
  DeviceClockModel model;
  EXPECT_FALSE(model.to_host(Time::from_ns(0)).has_value());
  model.observe(Time::from_ns(1000), Time::from_ns(5000));
  EXPECT_EQ(model.to_host(Time::from_ns(2000))->ns(), 6000);
}

TEST(DeviceClockModel, RejectsInvalidOptions) {
  DeviceClockModelOptions o;
  o.window_bins = 1;
  EXPECT_THROW(DeviceClockModel{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn
