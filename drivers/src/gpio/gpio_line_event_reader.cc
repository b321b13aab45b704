#include "cairn/drivers/gpio/gpio_line_event_reader.h"

#include <gpiod.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <stdexcept>
#include <utility>

#include "cairn/drivers/transport/socket_timestamp.h"
#include "../transport/poll_wait.h"

namespace cairn::drivers {
namespace {

// A CLOCK_MONOTONIC stamp is never in the future; more than this ahead means another clock.
constexpr Duration kMaxFutureMonotonic = Duration::seconds(1.0);
constexpr Duration kMaxFutureRealtime = Duration::milliseconds(1);

}  // namespace

GpioEdgeSelection parse_gpio_edge_selection(std::string_view name) {
  if (name == "rising") return GpioEdgeSelection::kRising;
  if (name == "falling") return GpioEdgeSelection::kFalling;
  if (name == "both") return GpioEdgeSelection::kBoth;
  throw std::invalid_argument("GPIO edge '" + std::string(name) + "': expected rising, falling or both");
}

const char* to_string(GpioEdgeSelection edges) {
  switch (edges) {
    case GpioEdgeSelection::kRising: return "rising";
    case GpioEdgeSelection::kFalling: return "falling";
    case GpioEdgeSelection::kBoth: return "both";
  }
  return "both";
}

GpioEventClock resolve_gpio_event_time(std::int64_t stamp_ns, Time monotonic_now, Time realtime_now,
                                       Time receive_time, Time& event_time) {
  const Time stamp = Time::from_ns(stamp_ns);
  if (stamp <= monotonic_now + kMaxFutureMonotonic) {
    event_time = stamp;
    return GpioEventClock::kMonotonic;
  }
  const Duration age = realtime_now - stamp;
  if (age >= -kMaxFutureRealtime && age <= kMaxPlausibleSocketAge) {
    event_time = monotonic_now - age;
    return GpioEventClock::kRealtimeConverted;
  }
  event_time = receive_time;
  return GpioEventClock::kReceiveTime;
}

GpioLineEventReader::GpioLineEventReader(GpioLineEventReaderOptions options)
    : options_(std::move(options)), counters_(std::make_unique<TransportCounters>()) {
  handle_ = open_gpio_line(options_.chip, options_.line);
  const int flags = options_.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  int r = -1;
  switch (options_.edges) {
    case GpioEdgeSelection::kRising:
      r = ::gpiod_line_request_rising_edge_events_flags(handle_.line, options_.consumer.c_str(), flags);
      break;
    case GpioEdgeSelection::kFalling:
      r = ::gpiod_line_request_falling_edge_events_flags(handle_.line, options_.consumer.c_str(), flags);
      break;
    case GpioEdgeSelection::kBoth:
      r = ::gpiod_line_request_both_edges_events_flags(handle_.line, options_.consumer.c_str(), flags);
      break;
  }
  if (r != 0) {
    throw std::runtime_error(detail::errno_message(
        gpio_line_label(options_.chip, options_.line) + ": cannot request " + to_string(options_.edges) +
            " edge events (line busy or not an input?)",
        errno));
  }
}

GpioLineEventReader::GpioLineEventReader(GpioLineEventReader&&) noexcept = default;
GpioLineEventReader& GpioLineEventReader::operator=(GpioLineEventReader&&) noexcept = default;
GpioLineEventReader::~GpioLineEventReader() = default;

GpioReadResult GpioLineEventReader::read(std::span<GpioEdge> out, Duration timeout) {
  GpioReadResult result;
  if (out.empty()) return result;
  const std::int64_t wait_ns = timeout.ns() > 0 ? timeout.ns() : 0;
  const timespec wait{static_cast<time_t>(wait_ns / 1000000000), static_cast<long>(wait_ns % 1000000000)};
  const int ready = ::gpiod_line_event_wait(handle_.line, &wait);
  if (ready == 0 || (ready < 0 && errno == EINTR)) {
    if (ready < 0) counters_->add_interrupted(); else counters_->add_timeout();
    return result;
  }
  const auto fail = [&](int e) {
    counters_->add_os_error();
    result.status = ReceiveStatus::kError;
    result.error_number = e;
    result.receive_time = monotonic_now();
    return result;
  };
  if (ready < 0) return fail(errno);
  std::array<gpiod_line_event, kGpioMaxEventsPerRead> events{};
  const unsigned int want = static_cast<unsigned int>(std::min(out.size(), events.size()));
  const int n = ::gpiod_line_event_read_multiple(handle_.line, events.data(), want);
  if (n < 0) return fail(errno);
  result.receive_time = monotonic_now();
  const Time realtime = realtime_now();
  for (int i = 0; i < n; ++i) {
    const gpiod_line_event& ev = events[static_cast<std::size_t>(i)];
    GpioEdge& edge = out[static_cast<std::size_t>(i)];
    edge.receive_time = result.receive_time;
    edge.line = options_.line;
    edge.direction = ev.event_type == GPIOD_LINE_EVENT_FALLING_EDGE ? GpioEdge::Direction::kFalling
                                                                    : GpioEdge::Direction::kRising;
    const std::int64_t stamp_ns = static_cast<std::int64_t>(ev.ts.tv_sec) * 1000000000 + ev.ts.tv_nsec;
    event_clock_ = resolve_gpio_event_time(stamp_ns, result.receive_time, realtime, result.receive_time, edge.event_time);
    if (event_clock_ != GpioEventClock::kMonotonic) counters_->add_clock_fallback();
    counters_->add_packet(1);
  }
  result.status = ReceiveStatus::kOk;
  result.events = static_cast<std::size_t>(n);
  return result;
}

std::optional<bool> GpioLineEventReader::value() const {
  const int v = ::gpiod_line_get_value(handle_.line);
  if (v < 0) return std::nullopt;
  return v != 0;
}

}  // namespace cairn::drivers
