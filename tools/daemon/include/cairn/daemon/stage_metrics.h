#pragma once
// What every pipeline thread (device source or stage) reports to the health monitor: a heartbeat, how
// much it processed, and latency. Written by its own thread, read by the monitor; all lock-free.

#include <atomic>
#include <cstdint>
#include <string>

#include "cairn/core/latency_histogram.h"
#include "cairn/core/time.h"

namespace cairn::daemon {

struct StageMetrics {
  explicit StageMetrics(std::string stage_name) : name(std::move(stage_name)) {}

  void beat(Time now) { heartbeat_ns.store(now.ns(), std::memory_order_relaxed); }
  Time last_heartbeat() const { return Time::from_ns(heartbeat_ns.load(std::memory_order_relaxed)); }

  const std::string name;
  std::atomic<std::int64_t> heartbeat_ns{0};
  std::atomic<std::uint64_t> processed{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<bool> running{false};
  LatencyHistogram handover_latency;    // queue push -> pop
  LatencyHistogram processing_latency;  // pop -> done
};

}  // namespace cairn::daemon
