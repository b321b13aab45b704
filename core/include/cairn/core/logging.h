#pragma once
// One spdlog logger per module ("core", "drivers", "daemon", ...), created on first use and shared.
// RateLimitedLog lets a hot path warn about a recurring condition without flooding the journal: it logs
// the first occurrence, then at most once per period with the number of suppressed repeats.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "cairn/core/time.h"

namespace cairn {

// Thread-safe. Never returns null.
std::shared_ptr<spdlog::logger> logger(std::string_view module);

// Sets the level of every cairn logger ("trace" .. "off"); throws std::invalid_argument otherwise.
void set_log_level(std::string_view level);

class RateLimitedLog {
 public:
  explicit RateLimitedLog(Duration period) : period_ns_(period.ns()) {}

  // True when the caller should log now; `suppressed` receives how many calls were swallowed since the
  // last logged one. Lock-free; safe from any thread.
  bool should_log(Time now, std::uint64_t& suppressed);

  template <typename... Args>
  void warn(spdlog::logger& log, spdlog::format_string_t<Args...> fmt, Args&&... args) {
    std::uint64_t suppressed = 0;
    if (!should_log(monotonic_now(), suppressed)) return;
    if (suppressed > 0) {
      log.warn("{} (repeated {} more times)", fmt::format(fmt, std::forward<Args>(args)...), suppressed);
    } else {
      log.warn(fmt, std::forward<Args>(args)...);
    }
  }

 private:
  std::int64_t period_ns_;
  std::atomic<std::int64_t> last_logged_ns_{INT64_MIN};
  std::atomic<std::uint64_t> suppressed_{0};
};

}  // namespace cairn
