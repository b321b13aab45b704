// The GPIO transports without hardware: this sandbox (and CI) has no /dev/gpiochip*, and Debian's
// kernel has neither gpio-sim nor gpio-mockup (protocols.md §7.4), so only the error paths and the
// pure clock decision run here. With a chip present, the missing-chip tests skip.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/gpio/gpio_line_event_reader.h"
#include "cairn/drivers/gpio/gpio_output_line.h"

namespace cairn::drivers {
namespace {

constexpr const char* kMissingChip = "gpiochip-cairn-test-missing";

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no exception";
}

TEST(GpioLineEventReader, MissingChipErrorNamesChipLineAndErrno) {
  GpioLineEventReaderOptions o;
  o.chip = kMissingChip;
  o.line = 17;
  const std::string what = error_message([&] { GpioLineEventReader reader(o); });
  EXPECT_EQ(what, std::string("GPIO ") + kMissingChip + " line 17: cannot open chip: No such file or directory");
}

TEST(GpioLineEventReader, MissingDefaultChipIsReportedWhenTheMachineHasNoGpio) {
  if (std::filesystem::exists("/dev/gpiochip0")) GTEST_SKIP() << "this machine has /dev/gpiochip0";
  GpioLineEventReaderOptions o;
  o.chip = "gpiochip0";
  o.line = 17;
  o.edges = GpioEdgeSelection::kBoth;
  const std::string what = error_message([&] { GpioLineEventReader reader(o); });
  EXPECT_EQ(what.rfind("GPIO gpiochip0 line 17: cannot open chip: ", 0), 0U) << what;
  o.chip = "/dev/gpiochip0";
  EXPECT_EQ(error_message([&] { GpioLineEventReader reader(o); }),
            "GPIO /dev/gpiochip0 line 17: cannot open chip: No such file or directory");
}

TEST(GpioOutputLine, MissingChipErrorNamesChipAndLine) {
  GpioOutputLineOptions o;
  o.chip = kMissingChip;
  o.line = 5;
  EXPECT_EQ(error_message([&] { GpioOutputLine line(o); }),
            std::string("GPIO ") + kMissingChip + " line 5: cannot open chip: No such file or directory");
}

TEST(GpioEdgeSelection, ParsesTheProfileEdgeNames) {
  EXPECT_EQ(parse_gpio_edge_selection("rising"), GpioEdgeSelection::kRising);
  EXPECT_EQ(parse_gpio_edge_selection("falling"), GpioEdgeSelection::kFalling);
  EXPECT_EQ(parse_gpio_edge_selection("both"), GpioEdgeSelection::kBoth);
  EXPECT_THROW(parse_gpio_edge_selection("Rising"), std::invalid_argument);
  EXPECT_STREQ(to_string(GpioEdgeSelection::kBoth), "both");
}

TEST(GpioEventClock, MonotonicStampsAreKeptRealtimeStampsConvertedGarbageReplaced) {
  const Time mono = Time::from_ns(5'000'000'000'000);             // 5000 s of uptime
  const Time real = Time::from_ns(1'765'000'000'000'000'000);     // December 2025
  const Time rx = mono + Duration::microseconds(3);
  Time t;
  // Kernel ≥ 5.7: a monotonic edge 2 ms before the read.
  EXPECT_EQ(resolve_gpio_event_time((mono - Duration::milliseconds(2)).ns(), mono, real, rx, t),
            GpioEventClock::kMonotonic);
  EXPECT_EQ(t, mono - Duration::milliseconds(2));
  // Kernel < 5.7: the same edge stamped with CLOCK_REALTIME keeps its 2 ms age.
  EXPECT_EQ(resolve_gpio_event_time((real - Duration::milliseconds(2)).ns(), mono, real, rx, t),
            GpioEventClock::kRealtimeConverted);
  EXPECT_EQ(t, mono - Duration::milliseconds(2));
  // Neither clock fits (far future): stamped with the receive time.
  EXPECT_EQ(resolve_gpio_event_time(real.ns() + 3'600'000'000'000, mono, real, rx, t), GpioEventClock::kReceiveTime);
  EXPECT_EQ(t, rx);
}

}  // namespace
}  // namespace cairn::drivers
