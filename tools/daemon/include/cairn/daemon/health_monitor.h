#pragma once
// Periodic health of the whole process: per-source liveness (age of the last packet against the
// expected rate), per-thread heartbeats and latency, queue depth and drops, process CPU and RSS.
// sample() is called by the supervisor (main) thread once per HealthOptions::period_s; everything it
// reads is an atomic written by the pipeline threads, so it never blocks them.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/time.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/process_stats.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage_metrics.h"

namespace cairn::daemon {

struct SourceHealth {
  std::string name;
  bool monitored = false;  // expected_rate_hz > 0
  bool alive = true;
  bool critical = true;
  double silence_s = 0.0;  // since the last packet (or since start when none arrived)
  // Measured over the last period, in the unit expected_rate_hz is given in: packets (datagrams, CAN
  // frames, V4L2 frames, GPIO edges) for most transports; for serial sources the frames their decoder
  // stage found (SourceCounters::frames), since a read() chunk may hold part of a frame or several.
  double rate_hz = 0.0;
  std::uint64_t packets = 0;
  std::uint64_t frames = 0;  // serial sources: decoded frames (see rate_hz)
  std::uint64_t bytes = 0;
  std::uint64_t receive_errors = 0;
  std::uint64_t truncated = 0;
  std::uint64_t pool_exhausted = 0;
};

struct ThreadHealth {
  std::string name;
  bool alive = true;  // heartbeat younger than HealthOptions::stage_stall_s (or the thread has exited)
  double heartbeat_age_s = 0.0;
  std::uint64_t processed = 0;
  std::uint64_t errors = 0;
  double handover_p50_us = 0.0;
  double handover_p99_us = 0.0;
  double processing_p99_us = 0.0;
  bool measured_latency = false;  // sources have no input queue
};

struct QueueHealth {
  std::string name;
  std::string policy;
  QueueStats stats;
};

struct HealthSnapshot {
  Time at;
  std::vector<SourceHealth> sources;
  std::vector<ThreadHealth> threads;
  std::vector<QueueHealth> queues;
  ProcessUsage process;
  bool all_threads_alive = true;

  // "ok | lidar 754 Hz, imu 400 Hz | drops 0 | cpu 23% rss 81 MB" — for systemd STATUS=.
  std::string one_line() const;
  nlohmann::json to_json() const;
};

class HealthMonitor {
 public:
  HealthMonitor(const RobotProfile& profile, std::vector<const SourceCounters*> sources,
                std::vector<StageMetrics*> threads, std::vector<const BoundedQueue*> queues, Time started);

  HealthSnapshot sample(Time now);

 private:
  const RobotProfile& profile_;
  std::vector<const SourceCounters*> sources_;
  std::vector<StageMetrics*> threads_;
  std::vector<const BoundedQueue*> queues_;
  Time started_;
  Time last_sample_;
  std::vector<std::uint64_t> last_counts_;  // packets or frames (see SourceHealth::rate_hz) at the last sample
  ProcessStatsSampler process_;
};

}  // namespace cairn::daemon
