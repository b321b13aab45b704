#include "cairn/core/logging.h"

#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace cairn {
namespace {
struct LoggerRegistry {
  std::mutex mutex;  // only taken when a module first asks for its logger, never on a hot path
  std::unordered_map<std::string, std::shared_ptr<spdlog::logger>> loggers;
  spdlog::level::level_enum level = spdlog::level::info;
};

LoggerRegistry& registry() {
  static LoggerRegistry r;
  return r;
}
}  // namespace

std::shared_ptr<spdlog::logger> logger(std::string_view module) {
  LoggerRegistry& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.loggers.find(std::string(module));
  if (it != r.loggers.end()) return it->second;
  static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto log = std::make_shared<spdlog::logger>(std::string(module), sink);
  log->set_level(r.level);
  log->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%n] [%^%l%$] %v");
  r.loggers.emplace(std::string(module), log);
  return log;
}

void set_log_level(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("unknown log level '" + std::string(level) +
                                "'; expected trace, debug, info, warn, error, critical or off");
  }
  LoggerRegistry& r = registry();
  std::lock_guard lock(r.mutex);
  r.level = parsed;
  for (auto& [name, log] : r.loggers) log->set_level(parsed);
}

bool RateLimitedLog::should_log(Time now, std::uint64_t& suppressed) {
  std::int64_t last = last_logged_ns_.load(std::memory_order_relaxed);
  if (last != INT64_MIN && now.ns() - last < period_ns_) {
    suppressed_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (!last_logged_ns_.compare_exchange_strong(last, now.ns(), std::memory_order_relaxed)) {
    suppressed_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  suppressed = suppressed_.exchange(0, std::memory_order_relaxed);
  return true;
}

}  // namespace cairn
