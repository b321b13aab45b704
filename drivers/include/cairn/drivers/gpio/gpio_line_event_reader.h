#pragma once
// Edge events of one GPIO input line via libgpiod 1.6 (protocols.md §7.3): the line is requested for
// rising, falling or both edges; read() waits with gpiod_line_event_wait and drains up to 16 queued
// events (the kernel queue depth) with gpiod_line_event_read_multiple into cairn::GpioEdge values.
//
// Timestamps: the kernel stamps uAPI v1 events with CLOCK_MONOTONIC since Linux 5.7 and CLOCK_REALTIME
// before, and nothing says which. Each event is checked against clock_gettime(CLOCK_MONOTONIC): a time
// more than 1 s in the future can only be CLOCK_REALTIME and is converted (realtime_stamp_to_monotonic);
// if that is implausible too, the event is stamped with the receive time. event_clock() reports what
// the last event needed, counters().clock_fallbacks counts the converted or re-stamped events.
//
// With active_low the line is requested with GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW: values and edges are
// then logical (a "rising" event is a physical falling edge, §7.3).
//
// Threading: one thread calls read() / value(); counters() from any thread. Construction throws
// std::runtime_error "GPIO gpiochip0 line 17: cannot open chip: No such file or directory" and similar;
// read() never throws.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"
#include "cairn/drivers/gpio/gpio_chip.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"

namespace cairn::drivers {

enum class GpioEdgeSelection : std::uint8_t { kRising, kFalling, kBoth };

// "rising" | "falling" | "both" (the profile's gpio.edge); throws std::invalid_argument otherwise.
GpioEdgeSelection parse_gpio_edge_selection(std::string_view name);
const char* to_string(GpioEdgeSelection edges);

enum class GpioEventClock : std::uint8_t {
  kUnknown,             // no event read yet
  kMonotonic,           // kernel ≥ 5.7: used as is
  kRealtimeConverted,   // old kernel: CLOCK_REALTIME converted to CLOCK_MONOTONIC
  kReceiveTime,         // implausible stamp: the event carries its receive time
};

// The clock decision above as a pure function: `stamp_ns` from the kernel, the two clocks sampled now
// and the receive time. Writes the CLOCK_MONOTONIC event time to `event_time` and says which rule applied.
GpioEventClock resolve_gpio_event_time(std::int64_t stamp_ns, Time monotonic_now, Time realtime_now,
                                       Time receive_time, Time& event_time);

struct GpioLineEventReaderOptions {
  std::string chip = "gpiochip0";    // name, path, label or number (gpiod_chip_open_lookup)
  std::uint32_t line = 0;            // line offset on the chip
  GpioEdgeSelection edges = GpioEdgeSelection::kRising;
  bool active_low = false;           // request the line ACTIVE_LOW (logical edges)
  std::string consumer = "cairnd";   // shown by gpioinfo
};

inline constexpr std::size_t kGpioMaxEventsPerRead = 16;  // kernel v1 event queue depth

struct GpioReadResult {
  ReceiveStatus status = ReceiveStatus::kTimeout;  // kOk, kTimeout, kError (errno in error_number)
  std::size_t events = 0;                          // edges written to the caller's span
  Time receive_time;                               // monotonic_now() right after the read
  int error_number = 0;

  bool ok() const { return status == ReceiveStatus::kOk; }
};

class GpioLineEventReader {
 public:
  explicit GpioLineEventReader(GpioLineEventReaderOptions options);
  GpioLineEventReader(GpioLineEventReader&&) noexcept;
  GpioLineEventReader& operator=(GpioLineEventReader&&) noexcept;
  ~GpioLineEventReader();

  // Waits up to `timeout` for edges and writes up to min(out.size(), 16) of them. Allocation-free.
  GpioReadResult read(std::span<GpioEdge> out, Duration timeout);

  // The line's current (logical) value, nullopt when the read fails.
  std::optional<bool> value() const;

  GpioEventClock event_clock() const { return event_clock_; }
  const GpioLineEventReaderOptions& options() const { return options_; }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }

 private:
  GpioLineEventReaderOptions options_;
  GpioLineHandle handle_;
  GpioEventClock event_clock_ = GpioEventClock::kUnknown;
  std::unique_ptr<TransportCounters> counters_;
};

}  // namespace cairn::drivers
