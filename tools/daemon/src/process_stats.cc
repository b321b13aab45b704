#include "cairn/daemon/process_stats.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace cairn::daemon {
namespace {

// Reads a small /proc file into `buffer` (NUL-terminated); returns the length or 0 on failure.
std::size_t read_small_file(const char* path, char* buffer, std::size_t capacity) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  std::size_t used = 0;
  while (used + 1 < capacity) {
    const ssize_t n = ::read(fd, buffer + used, capacity - 1 - used);
    if (n <= 0) break;
    used += static_cast<std::size_t>(n);
  }
  ::close(fd);
  buffer[used] = '\0';
  return used;
}

struct CpuAndSwitches {
  std::int64_t cpu_us = 0;
  std::uint64_t voluntary = 0;
  std::uint64_t involuntary = 0;
  std::uint64_t peak_rss_bytes = 0;
};

CpuAndSwitches read_rusage() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  CpuAndSwitches out;
  out.cpu_us = (static_cast<std::int64_t>(usage.ru_utime.tv_sec) + usage.ru_stime.tv_sec) * 1000000 +
               usage.ru_utime.tv_usec + usage.ru_stime.tv_usec;
  out.voluntary = static_cast<std::uint64_t>(usage.ru_nvcsw);
  out.involuntary = static_cast<std::uint64_t>(usage.ru_nivcsw);
  out.peak_rss_bytes = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024;  // ru_maxrss is in KiB
  return out;
}

}  // namespace

std::uint64_t current_rss_bytes() {
  // statm: size resident shared text lib data dt, in pages.
  char buffer[128];
  if (read_small_file("/proc/self/statm", buffer, sizeof(buffer)) == 0) return 0;
  char* cursor = buffer;
  std::strtoull(cursor, &cursor, 10);
  const unsigned long long resident_pages = std::strtoull(cursor, nullptr, 10);
  return static_cast<std::uint64_t>(resident_pages) * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

std::uint32_t current_thread_count() {
  // stat: "pid (comm) state ppid ..." — comm may contain spaces and parentheses, so fields are
  // counted from the last ')'. num_threads is field 20; after ')' come field 3 (state) onwards.
  char buffer[1024];
  if (read_small_file("/proc/self/stat", buffer, sizeof(buffer)) == 0) return 0;
  const char* cursor = std::strrchr(buffer, ')');
  if (cursor == nullptr) return 0;
  ++cursor;
  for (int field = 3; field <= 20; ++field) {
    while (*cursor == ' ') ++cursor;
    if (*cursor == '\0') return 0;
    if (field == 20) return static_cast<std::uint32_t>(std::strtoul(cursor, nullptr, 10));
    while (*cursor != ' ' && *cursor != '\0') ++cursor;
  }
  return 0;
}

ProcessStatsSampler::ProcessStatsSampler() : last_time_(monotonic_now()) {
  const CpuAndSwitches now = read_rusage();
  last_cpu_us_ = now.cpu_us;
  last_voluntary_ = now.voluntary;
  last_involuntary_ = now.involuntary;
}

ProcessUsage ProcessStatsSampler::sample() {
  const Time now = monotonic_now();
  const CpuAndSwitches usage = read_rusage();
  ProcessUsage out;
  out.interval = now - last_time_;
  if (out.interval > Duration()) {
    out.cpu_percent = 100.0 * static_cast<double>(usage.cpu_us - last_cpu_us_) * 1e3 /
                      static_cast<double>(out.interval.ns());
  }
  out.rss_bytes = current_rss_bytes();
  out.peak_rss_bytes = usage.peak_rss_bytes;
  out.threads = current_thread_count();
  out.voluntary_context_switches = usage.voluntary - last_voluntary_;
  out.involuntary_context_switches = usage.involuntary - last_involuntary_;
  last_time_ = now;
  last_cpu_us_ = usage.cpu_us;
  last_voluntary_ = usage.voluntary;
  last_involuntary_ = usage.involuntary;
  return out;
}

}  // namespace cairn::daemon
