#include "cairn/core/time.h"

#include <ctime>

#include <fmt/format.h>

namespace cairn {
namespace {
Time read_clock(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return Time::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec);
}
}  // namespace

Time monotonic_now() { return read_clock(CLOCK_MONOTONIC); }
Time realtime_now() { return read_clock(CLOCK_REALTIME); }

std::string to_string(Duration d) { return fmt::format("{:.9f} s", d.to_seconds()); }

}  // namespace cairn
