#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/gpio/status_beacon_pattern.h"

namespace cairn::drivers {
namespace {

Duration ms(std::int64_t v) { return Duration::milliseconds(v); }

// Records every level written; can be told to fail.
class RecordingOutput final : public BinaryOutput {
 public:
  Result<void> set(bool on) override {
    if (fail) return Error{"write failed"};
    writes.push_back(on);
    return {};
  }
  std::vector<bool> writes;
  bool fail = false;
};

// Fraction of a period the beacon is lit, sampled every millisecond.
double duty_cycle(AutonomyMode mode) {
  int on = 0;
  for (int t = 0; t < 1000; ++t) on += beacon_on(mode, ms(t)) ? 1 : 0;
  return on / 1000.0;
}

TEST(StatusBeaconPattern, EachModeHasItsOwnPattern) {
  EXPECT_DOUBLE_EQ(duty_cycle(AutonomyMode::kTeleop), 1.0);
  EXPECT_DOUBLE_EQ(duty_cycle(AutonomyMode::kAutonomous), 0.5);
  EXPECT_DOUBLE_EQ(duty_cycle(AutonomyMode::kEstop), 0.5);
  EXPECT_DOUBLE_EQ(duty_cycle(AutonomyMode::kFault), 0.2);
  // Slow blink: on 0–499 ms, off 500–999 ms, repeating.
  EXPECT_TRUE(beacon_on(AutonomyMode::kAutonomous, ms(499)));
  EXPECT_FALSE(beacon_on(AutonomyMode::kAutonomous, ms(500)));
  EXPECT_TRUE(beacon_on(AutonomyMode::kAutonomous, ms(1000)));
  // Fast blink at 5 Hz.
  EXPECT_TRUE(beacon_on(AutonomyMode::kEstop, ms(0)));
  EXPECT_FALSE(beacon_on(AutonomyMode::kEstop, ms(150)));
  EXPECT_TRUE(beacon_on(AutonomyMode::kEstop, ms(200)));
  // Double flash: two on-phases per second.
  EXPECT_TRUE(beacon_on(AutonomyMode::kFault, ms(50)));
  EXPECT_FALSE(beacon_on(AutonomyMode::kFault, ms(150)));
  EXPECT_TRUE(beacon_on(AutonomyMode::kFault, ms(250)));
  EXPECT_FALSE(beacon_on(AutonomyMode::kFault, ms(400)));
  EXPECT_TRUE(beacon_on(AutonomyMode::kFault, ms(1050)));
  EXPECT_TRUE(beacon_on(AutonomyMode::kAutonomous, ms(-5)));
}

TEST(StatusBeacon, WritesOnlyOnLevelChangesAndRestartsThePatternOnModeChange) {
  RecordingOutput out;
  const Time t0 = Time::from_ns(1'000'000'000);
  StatusBeacon beacon(out, AutonomyMode::kAutonomous, t0);
  for (int t = 0; t < 2000; t += 10) ASSERT_TRUE(beacon.update(t0 + ms(t)).ok());
  EXPECT_EQ(out.writes, (std::vector<bool>{true, false, true, false}));
  out.writes.clear();
  beacon.set_mode(AutonomyMode::kEstop, t0 + ms(2250));  // the beacon was last written "off"
  ASSERT_TRUE(beacon.update(t0 + ms(2250)).ok());
  EXPECT_EQ(out.writes, (std::vector<bool>{true}));  // the new mode shows at once
  ASSERT_TRUE(beacon.update(t0 + ms(2360)).ok());
  EXPECT_EQ(out.writes, (std::vector<bool>{true, false}));
  EXPECT_EQ(beacon.mode(), AutonomyMode::kEstop);
}

TEST(StatusBeacon, FailedWriteIsCountedAndRetried) {
  RecordingOutput out;
  StatusBeacon beacon(out, AutonomyMode::kTeleop, Time::from_ns(0));
  out.fail = true;
  EXPECT_FALSE(beacon.update(Time::from_ns(1)).ok());
  EXPECT_EQ(beacon.write_failures(), 1U);
  out.fail = false;
  EXPECT_TRUE(beacon.update(Time::from_ns(2)).ok());
  EXPECT_EQ(out.writes, (std::vector<bool>{true}));
}

}  // namespace
}  // namespace cairn::drivers
