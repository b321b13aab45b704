#pragma once
// Process CPU, memory and thread count for the health tick. CPU comes from getrusage(RUSAGE_SELF)
// (user + system time of every thread, µs resolution) over the monotonic interval since the previous
// sample; RSS from /proc/self/statm; threads from /proc/self/stat. One sample costs three syscalls
// and two small /proc reads into stack buffers, no allocation.
//
// Threading: a sampler keeps the previous sample, so one thread (the health tick) owns it.

#include <cstdint>

#include "cairn/core/time.h"

namespace cairn::daemon {

struct ProcessUsage {
  // CPU time used by the whole process over the interval, in % of one core (a busy 4-thread process
  // reads ~400). 0 for an interval of zero length.
  double cpu_percent = 0.0;
  Duration interval;                        // wall (monotonic) time the percentage covers
  std::uint64_t rss_bytes = 0;              // resident set size now; 0 when /proc is unreadable
  std::uint64_t peak_rss_bytes = 0;         // ru_maxrss: the largest RSS so far
  std::uint32_t threads = 0;                // live threads now; 0 when /proc is unreadable
  std::uint64_t voluntary_context_switches = 0;    // since the previous sample (blocking waits)
  std::uint64_t involuntary_context_switches = 0;  // since the previous sample (preempted: CPU contention)
};

class ProcessStatsSampler {
 public:
  // The first sample() covers the interval since construction.
  ProcessStatsSampler();

  ProcessUsage sample();

 private:
  Time last_time_;
  std::int64_t last_cpu_us_ = 0;
  std::uint64_t last_voluntary_ = 0;
  std::uint64_t last_involuntary_ = 0;
};

// Current RSS from /proc/self/statm in bytes (0 when unreadable). Allocation-free.
std::uint64_t current_rss_bytes();

// Current thread count from /proc/self/stat (0 when unreadable). Allocation-free.
std::uint32_t current_thread_count();

}  // namespace cairn::daemon
