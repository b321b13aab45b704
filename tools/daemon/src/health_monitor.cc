#include "cairn/daemon/health_monitor.h"

#include <algorithm>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace cairn::daemon {
namespace {
double us(Duration d) { return d.to_seconds() * 1e6; }
}  // namespace

HealthMonitor::HealthMonitor(const RobotProfile& profile, std::vector<const SourceCounters*> sources,
                             std::vector<StageMetrics*> threads, std::vector<const BoundedQueue*> queues, Time started)
    : profile_(profile),
      sources_(std::move(sources)),
      threads_(std::move(threads)),
      queues_(std::move(queues)),
      started_(started),
      last_sample_(started),
      last_counts_(sources_.size(), 0) {}

HealthSnapshot HealthMonitor::sample(Time now) {
  HealthSnapshot h;
  h.at = now;
  const double period_s = std::max(1e-6, (now - last_sample_).to_seconds());
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    const SourceOptions& options = profile_.sources[i];
    const SourceCounters& c = *sources_[i];
    SourceHealth s;
    s.name = options.name;
    s.critical = options.critical;
    s.monitored = options.expected_rate_hz > 0.0;
    s.packets = c.packets.load(std::memory_order_relaxed);
    s.frames = c.frames.load(std::memory_order_relaxed);
    s.bytes = c.bytes.load(std::memory_order_relaxed);
    s.receive_errors = c.receive_errors.load(std::memory_order_relaxed);
    s.truncated = c.truncated.load(std::memory_order_relaxed);
    s.pool_exhausted = c.pool_exhausted.load(std::memory_order_relaxed);
    const std::int64_t last_ns = c.last_packet_ns.load(std::memory_order_relaxed);
    const Time last = last_ns == INT64_MIN ? started_ : Time::from_ns(last_ns);
    s.silence_s = (now - last).to_seconds();
    const std::uint64_t count = options.transport == TransportKind::kSerial ? s.frames : s.packets;
    s.rate_hz = static_cast<double>(count - last_counts_[i]) / period_s;
    last_counts_[i] = count;
    if (s.monitored) {
      const double allowed_s =
          std::max(profile_.health.min_silence_s, profile_.health.liveness_factor / options.expected_rate_hz);
      s.alive = s.silence_s <= allowed_s;
    }
    h.sources.push_back(s);
  }
  for (StageMetrics* m : threads_) {
    ThreadHealth t;
    t.name = m->name;
    t.heartbeat_age_s = (now - m->last_heartbeat()).to_seconds();
    // A thread that has exited on purpose (end of replay) is not stalled.
    t.alive = !m->running.load(std::memory_order_relaxed) || t.heartbeat_age_s <= profile_.health.stage_stall_s;
    t.processed = m->processed.load(std::memory_order_relaxed);
    t.errors = m->errors.load(std::memory_order_relaxed);
    t.handover_p50_us = us(m->handover_latency.quantile(0.5));
    t.handover_p99_us = us(m->handover_latency.quantile(0.99));
    t.processing_p99_us = us(m->processing_latency.quantile(0.99));
    t.measured_latency = m->handover_latency.count() > 0;
    h.all_threads_alive = h.all_threads_alive && t.alive;
    h.threads.push_back(t);
  }
  for (const BoundedQueue* q : queues_) {
    h.queues.push_back(QueueHealth{q->name(), to_string(q->policy()), q->stats()});
  }
  h.process = process_.sample();
  last_sample_ = now;
  return h;
}

std::string HealthSnapshot::one_line() const {
  std::string line = all_threads_alive ? "ok" : "STALLED";
  std::vector<std::string> stalled;
  for (const ThreadHealth& t : threads) {
    if (!t.alive) stalled.push_back(t.name);
  }
  if (!stalled.empty()) line += fmt::format(" ({})", fmt::join(stalled, ","));
  line += " |";
  for (const SourceHealth& s : sources) {
    line += fmt::format(" {} {:.0f} Hz{}", s.name, s.rate_hz, s.monitored && !s.alive ? " DEAD" : "");
  }
  std::uint64_t drops = 0;
  bool alarm = false;
  for (const QueueHealth& q : queues) {
    drops += q.stats.dropped;
    alarm = alarm || q.stats.full_alarm;
  }
  line += fmt::format(" | drops {}{} | cpu {:.0f}% rss {:.0f} MB", drops, alarm ? " FULL" : "", process.cpu_percent,
                      static_cast<double>(process.rss_bytes) / 1e6);
  return line;
}

nlohmann::json HealthSnapshot::to_json() const {
  nlohmann::json j;
  j["all_threads_alive"] = all_threads_alive;
  for (const SourceHealth& s : sources) {
    j["sources"].push_back({{"name", s.name}, {"alive", s.alive}, {"monitored", s.monitored},
                            {"silence_s", s.silence_s}, {"rate_hz", s.rate_hz}, {"packets", s.packets}, {"frames", s.frames},
                            {"bytes", s.bytes}, {"receive_errors", s.receive_errors}, {"truncated", s.truncated},
                            {"pool_exhausted", s.pool_exhausted}});
  }
  for (const ThreadHealth& t : threads) {
    j["threads"].push_back({{"name", t.name}, {"alive", t.alive}, {"heartbeat_age_s", t.heartbeat_age_s},
                            {"processed", t.processed}, {"errors", t.errors},
                            {"handover_p50_us", t.handover_p50_us}, {"handover_p99_us", t.handover_p99_us},
                            {"processing_p99_us", t.processing_p99_us}});
  }
  for (const QueueHealth& q : queues) {
    j["queues"].push_back({{"name", q.name}, {"policy", q.policy}, {"depth", q.stats.depth},
                           {"high_water", q.stats.high_water}, {"capacity", q.stats.capacity},
                           {"pushed", q.stats.pushed}, {"dropped", q.stats.dropped},
                           {"full_events", q.stats.full_events}, {"full_alarm", q.stats.full_alarm}});
  }
  j["process"] = {{"cpu_percent", process.cpu_percent}, {"rss_bytes", process.rss_bytes},
                  {"threads", process.threads}};
  return j;
}

}  // namespace cairn::daemon
