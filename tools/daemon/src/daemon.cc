#include "cairn/daemon/daemon.h"

#include <signal.h>

#include <atomic>
#include <cerrno>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/logging.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/health_monitor.h"
#include "cairn/daemon/mapping_stage.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_packet_fanout.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/recorder_stage.h"
#include "cairn/daemon/replay_source.h"
#include "cairn/daemon/sd_notify.h"
#include "cairn/daemon/velodyne_stage.h"

namespace cairn::daemon {
namespace {

std::atomic<bool> g_stop_requested{false};

constexpr std::uint32_t kSweepBuffers = 6;
constexpr std::uint32_t kSweepQueueDepth = 4;
constexpr std::size_t kSweepPointCapacity = 400000;  // VLP-32C dual return at 5 Hz fits

bool is_velodyne(DeviceKind d) {
  return d == DeviceKind::kVelodyneVlp16 || d == DeviceKind::kVelodyneVlp32c || d == DeviceKind::kVelodyneHdl32e;
}

// Slot size per device: the largest payload the device sends, so no packet is truncated.
std::uint32_t slot_capacity_for(const SourceOptions& s) {
  switch (s.transport) {
    case TransportKind::kUdp:
      if (is_velodyne(s.device)) return 1536;
      return std::min<std::uint32_t>(s.udp.max_payload_bytes, 65536);
    case TransportKind::kSerial: return std::max<std::uint32_t>(s.serial.read_chunk_bytes, 64);
    case TransportKind::kCan: return 80;  // struct canfd_frame is 72 bytes
    case TransportKind::kGpio: return 64;
    case TransportKind::kV4l2: return s.v4l2.width * s.v4l2.height * 4 + 4096;
    case TransportKind::kReplayOnly: return 65536;
  }
  return 65536;
}

std::uint32_t slot_count_for(const SourceOptions& s, std::uint32_t consumers_depth) {
  const std::uint32_t capacity = slot_capacity_for(s);
  // Enough for every consumer queue to be full plus the slots being processed, capped at ~256 MB.
  const std::uint64_t wanted = static_cast<std::uint64_t>(consumers_depth) + 64;
  const std::uint64_t cap = std::max<std::uint64_t>(8, (256ULL << 20) / capacity);
  return static_cast<std::uint32_t>(std::min(wanted, cap));
}

QueueOverflowPolicy to_queue_policy(OverflowPolicy p) {
  return p == OverflowPolicy::kNeverDrop ? QueueOverflowPolicy::kNeverDrop : QueueOverflowPolicy::kDropOldest;
}

std::filesystem::path resolve_record_path(const DaemonOptions& o) {
  if (o.record) return o.record->is_absolute() ? *o.record : o.output_dir / *o.record;
  if (o.record_dir) {
    const std::int64_t ns = realtime_now().ns();
    const std::time_t secs = static_cast<std::time_t>(ns / 1000000000);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    char name[64];
    std::strftime(name, sizeof(name), "cairn-%Y%m%dT%H%M%SZ.mcap", &tm);
    return *o.record_dir / name;
  }
  return {};
}

// Everything one run owns, in construction order (destroyed in reverse).
struct Pipeline {
  RobotProfile profile;
  std::unique_ptr<RawStreamTable> streams;
  std::vector<std::unique_ptr<PacketPool>> pools;        // per source
  std::vector<std::unique_ptr<RawPacketFanout>> fanouts;  // per source
  std::vector<std::unique_ptr<SourceCounters>> counters;  // per source
  std::vector<std::unique_ptr<BoundedQueue>> queues;      // every queue, for health and lockstep
  std::unique_ptr<ObjectPool<LidarSweep>> sweeps;
  BoundedQueue* sweep_queue = nullptr;
  std::vector<std::unique_ptr<StageThread>> decoders;
  std::vector<VelodyneStage*> velodyne_stages;
  std::unique_ptr<StageThread> mapping;
  MappingStage* mapping_stage = nullptr;
  std::unique_ptr<StageThread> recorder;
  RecorderStage* recorder_stage = nullptr;
  std::vector<std::unique_ptr<DeviceSource>> live_sources;
  std::vector<std::string> unavailable_sources;
  std::unique_ptr<ReplaySource> replay;
  std::atomic<bool> stop_sources{false};

  BoundedQueue& make_queue(const std::string& name, std::uint32_t depth, QueueOverflowPolicy policy, WakeSignal* signal) {
    queues.push_back(std::make_unique<BoundedQueue>(name, depth, policy, signal));
    return *queues.back();
  }

  // Lockstep: every element pushed anywhere has been fully processed. Completion is counted after a
  // stage's downstream pushes, so reading all completions before all pushes makes equality exact.
  void wait_drained() const {
    int spins = 0;
    while (true) {
      std::uint64_t completed = 0;
      for (const auto& q : queues) completed += q->completed_count();
      std::uint64_t pushed = 0;
      for (const auto& q : queues) pushed += q->pushed_count();
      if (completed == pushed) return;
      if (++spins > 100) std::this_thread::yield();
    }
  }
};

void build(Pipeline& p, const DaemonOptions& o, const std::filesystem::path& record_path) {
  const bool replaying = o.replay.has_value();
  const bool back_pressure = replaying && (o.rate <= 0.0 || o.lockstep);
  p.streams = std::make_unique<RawStreamTable>(p.profile);
  const std::size_t n = p.profile.sources.size();

  // Stages first (their wake signals are the queues' consumers).
  p.sweeps = std::make_unique<ObjectPool<LidarSweep>>(kSweepBuffers, [] {
    LidarSweep s;
    s.cloud.reserve(kSweepPointCapacity);
    return s;
  });
  bool any_lidar = false;
  for (const SourceOptions& s : p.profile.sources) any_lidar = any_lidar || is_velodyne(s.device);
  const bool record = !record_path.empty();
  const RealtimeOptions& rt = p.profile.realtime;

  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    const std::uint32_t consumers = (record ? 1 : 0) + (is_velodyne(s.device) ? 1 : 0);
    p.pools.push_back(std::make_unique<PacketPool>(s.name, slot_count_for(s, s.queue.depth * consumers),
                                                   slot_capacity_for(s)));
    p.fanouts.push_back(std::make_unique<RawPacketFanout>(*p.pools.back()));
    p.counters.push_back(std::make_unique<SourceCounters>());
  }

  // Mapping stage, fed by every lidar decoder stage.
  if (any_lidar) {
    p.mapping = std::make_unique<StageThread>("mapping", rt.enabled ? rt.stage_priority - 5 : 0);
    p.sweep_queue = &p.make_queue("sweeps->mapping", kSweepQueueDepth,
                                  back_pressure ? QueueOverflowPolicy::kNeverDrop : QueueOverflowPolicy::kDropOldest,
                                  &p.mapping->wake_signal());
    auto stage = std::make_unique<MappingStage>(p.profile.mapping, *p.sweep_queue, *p.sweeps,
                                                o.write_map ? o.output_dir / "map.ply" : std::filesystem::path());
    p.mapping_stage = stage.get();
    p.mapping->set_stage(std::move(stage));
  }

  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    if (!is_velodyne(s.device)) continue;
    auto thread = std::make_unique<StageThread>("decode." + s.name, rt.enabled ? rt.stage_priority : 0);
    BoundedQueue& q = p.make_queue(s.name + "->decode", s.queue.depth, to_queue_policy(s.queue.overflow),
                                   &thread->wake_signal());
    auto stage = std::make_unique<VelodyneStage>(s, static_cast<std::uint32_t>(i), q, *p.pools[i],
                                                 *p.sweeps, *p.sweep_queue, back_pressure, p.stop_sources);
    p.velodyne_stages.push_back(stage.get());
    thread->set_stage(std::move(stage));
    p.fanouts[i]->add_consumer(q);
    p.decoders.push_back(std::move(thread));
  }

  if (record) {
    p.recorder = std::make_unique<StageThread>("recorder", 0);
    std::vector<RecorderInput> inputs;
    for (std::size_t i = 0; i < n; ++i) {
      const SourceOptions& s = p.profile.sources[i];
      BoundedQueue& q = p.make_queue(s.name + "->recorder", s.queue.depth, to_queue_policy(s.queue.overflow),
                                     &p.recorder->wake_signal());
      p.fanouts[i]->add_consumer(q);
      inputs.push_back(RecorderInput{&q, p.pools[i].get()});
    }
    if (record_path.has_parent_path()) std::filesystem::create_directories(record_path.parent_path());
    auto stage = std::make_unique<RecorderStage>(record_path, p.profile, *p.streams, std::move(inputs), o.lockstep);
    p.recorder_stage = stage.get();
    p.recorder->set_stage(std::move(stage));
  }

  if (replaying) {
    std::vector<RawPacketFanout*> fanouts;
    std::vector<SourceCounters*> counters;
    for (std::size_t i = 0; i < n; ++i) {
      fanouts.push_back(p.fanouts[i].get());
      counters.push_back(p.counters[i].get());
    }
    ReplayOptions r;
    r.rate = o.lockstep ? 0.0 : o.rate;
    r.lockstep = o.lockstep;
    p.replay = std::make_unique<ReplaySource>(*o.replay, *p.streams, std::move(fanouts), std::move(counters), r,
                                              [&p] { p.wait_drained(); });
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    try {
      p.live_sources.push_back(open_device_source(s, p.streams->streams_of(i), *p.fanouts[i], *p.counters[i],
                                                  p.profile.realtime.enabled ? p.profile.realtime.source_priority : 0));
    } catch (const std::exception& e) {
      // A robot with one dead sensor must still localise with the others: report it and go on.
      logger("daemon")->error("{}", e.what());
      p.unavailable_sources.push_back(s.name);
    }
  }
  if (p.live_sources.empty()) throw std::runtime_error("no source could be opened; nothing to do");
}

std::vector<StageMetrics*> all_threads(Pipeline& p) {
  std::vector<StageMetrics*> t;
  if (p.replay) t.push_back(&p.replay->metrics());
  for (auto& s : p.live_sources) t.push_back(&s->metrics());
  for (auto& d : p.decoders) t.push_back(&d->metrics());
  if (p.mapping) t.push_back(&p.mapping->metrics());
  if (p.recorder) t.push_back(&p.recorder->metrics());
  return t;
}

nlohmann::json summary_json(const Pipeline& p, const DaemonOptions& o, const std::filesystem::path& record_path) {
  nlohmann::json j;
  j["profile"] = p.profile.name;
  j["mode"] = o.replay ? (o.lockstep ? "replay-lockstep" : "replay") : "live";
  if (o.replay) j["replay"] = o.replay->filename().string();
  for (std::size_t i = 0; i < p.profile.sources.size(); ++i) {
    const SourceCounters& c = *p.counters[i];
    j["sources"][p.profile.sources[i].name] = {
        {"device", to_string(p.profile.sources[i].device)},
        {"packets", c.packets.load()},
        {"bytes", c.bytes.load()},
        {"truncated", c.truncated.load()},
        {"receive_errors", c.receive_errors.load()},
        {"pool_exhausted", c.pool_exhausted.load()}};
  }
  for (std::size_t k = 0; k < p.velodyne_stages.size(); ++k) {
    const LidarStageStats s = p.velodyne_stages[k]->stats();
    nlohmann::json reasons = nlohmann::json::object();
    for (const auto& [reason, count] : s.errors_by_reason) reasons[reason] = count;
    j["lidar"][p.decoders[k]->metrics().name] = {
        {"packets", s.packets},       {"position_packets", s.position_packets}, {"points", s.points},
        {"points_kept", s.points_kept}, {"sweeps", s.sweeps},                   {"sweeps_dropped", s.sweeps_dropped},
        {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons},
        {"return_mode_byte", s.last_return_mode}, {"product_id_byte", s.last_product_id}};
  }
  if (p.mapping_stage) {
    const MappingStats m = p.mapping_stage->stats();
    j["map"] = {{"sweeps", m.sweeps}, {"points_in", m.points_in}, {"points_inserted", m.points_inserted},
                {"voxels", m.voxels}, {"voxel_size_m", p.profile.mapping.voxel_size_m},
                {"file", p.mapping_stage->map_written() ? "map.ply" : ""}};
  }
  if (p.recorder_stage) {
    const RecorderStats r = p.recorder_stage->stats();
    j["recording"] = {{"file", record_path.filename().string()}, {"messages", r.messages}, {"bytes", r.bytes},
                      {"chunks", r.chunks}, {"write_errors", r.write_errors}};
  }
  for (const auto& q : p.queues) {
    const QueueStats s = q->stats();
    j["queues"][q->name()] = {{"policy", to_string(q->policy())}, {"pushed", s.pushed}, {"dropped", s.dropped}};
  }
  if (!p.unavailable_sources.empty()) j["unavailable_sources"] = p.unavailable_sources;
  return j;
}

void print_human_summary(const nlohmann::json& s, const HealthSnapshot& h, Duration wall, Duration recorded) {
  fmt::print("cairnd {} — profile {}\n", s.value("mode", ""), s.value("profile", ""));
  for (const auto& [name, src] : s["sources"].items()) {
    fmt::print("  source {:<10} {:<22} {:>8} packets {:>12} bytes  errors {}  truncated {}\n", name,
               src["device"].get<std::string>(), src["packets"].get<std::uint64_t>(), src["bytes"].get<std::uint64_t>(),
               src["receive_errors"].get<std::uint64_t>(), src["truncated"].get<std::uint64_t>());
  }
  if (s.contains("lidar")) {
    for (const auto& [name, l] : s["lidar"].items()) {
      fmt::print("  {:<17} decoded {} packets ({} position), {} points ({} in range), {} sweeps, {} decode errors, "
                 "return mode 0x{:02x}, product 0x{:02x}\n",
                 name, l["packets"].get<std::uint64_t>(), l["position_packets"].get<std::uint64_t>(),
                 l["points"].get<std::uint64_t>(), l["points_kept"].get<std::uint64_t>(), l["sweeps"].get<std::uint64_t>(),
                 l["decode_errors"].get<std::uint64_t>(), l["return_mode_byte"].get<std::uint32_t>(),
                 l["product_id_byte"].get<std::uint32_t>());
    }
  }
  if (s.contains("map")) {
    const auto& m = s["map"];
    fmt::print("  map               {} sweeps, {} points -> {} voxels of {} m{}\n", m["sweeps"].get<std::uint64_t>(),
               m["points_inserted"].get<std::uint64_t>(), m["voxels"].get<std::uint64_t>(),
               m["voxel_size_m"].get<double>(),
               m["file"].get<std::string>().empty() ? "" : ", written to " + m["file"].get<std::string>());
  }
  if (s.contains("recording")) {
    const auto& r = s["recording"];
    fmt::print("  recording         {} messages, {} chunks -> {}\n", r["messages"].get<std::uint64_t>(),
               r["chunks"].get<std::uint64_t>(), r["file"].get<std::string>());
  }
  std::uint64_t drops = 0;
  for (const auto& [name, q] : s["queues"].items()) drops += q["dropped"].get<std::uint64_t>();
  fmt::print("  queues            {} dropped\n", drops);
  for (const ThreadHealth& t : h.threads) {
    if (t.measured_latency) {
      fmt::print("  thread {:<16} {:>8} items  hand-over p50 {:.0f} us p99 {:.0f} us, processing p99 {:.0f} us\n",
                 t.name, t.processed, t.handover_p50_us, t.handover_p99_us, t.processing_p99_us);
    } else {
      fmt::print("  thread {:<16} {:>8} items\n", t.name, t.processed);
    }
  }
  const double rtf = wall.to_seconds() > 0 ? recorded.to_seconds() / wall.to_seconds() : 0.0;
  fmt::print("  wall time {:.2f} s, recorded time {:.2f} s ({:.1f}x real time), cpu {:.0f}%, rss {:.0f} MB\n",
             wall.to_seconds(), recorded.to_seconds(), rtf, h.process.cpu_percent,
             static_cast<double>(h.process.rss_bytes) / 1e6);
}

}  // namespace

void request_daemon_stop() { g_stop_requested.store(true); }

int run_daemon(const DaemonOptions& options) {
  auto log = logger("daemon");
  g_stop_requested.store(false);
  Pipeline p;
  std::filesystem::path record_path;
  try {
    p.profile = load_robot_profile(options.config);
    std::filesystem::create_directories(options.output_dir);
    record_path = resolve_record_path(options);
    build(p, options, record_path);
  } catch (const std::exception& e) {
    log->error("start-up failed: {}", e.what());
    return 1;
  }

  // Signals are taken synchronously by this supervisor thread only: block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const Time started = monotonic_now();
  const StallInjection* stall = options.stall ? &*options.stall : nullptr;
  if (p.recorder) p.recorder->start(stall);
  if (p.mapping) p.mapping->start(stall);
  for (auto& d : p.decoders) d->start(stall);
  for (auto& s : p.live_sources) s->start(p.stop_sources);
  if (p.replay) p.replay->start(p.stop_sources);

  std::vector<const SourceCounters*> counters;
  for (auto& c : p.counters) counters.push_back(c.get());
  std::vector<const BoundedQueue*> queues;
  for (auto& q : p.queues) queues.push_back(q.get());
  HealthMonitor health(p.profile, counters, all_threads(p), queues, started);

  SdNotifier notifier;
  const auto watchdog = notifier.watchdog_interval();
  (void)notifier.ready();  // no-op outside systemd; a lost datagram cannot be retried usefully
  log->info("running profile '{}' ({} sources{}{})", p.profile.name, p.profile.sources.size(),
            options.replay ? ", replay " + options.replay->string() : "",
            record_path.empty() ? "" : ", recording " + record_path.string());

  Duration health_period = Duration::seconds(p.profile.health.period_s);
  if (watchdog && *watchdog / 2 < health_period) health_period = *watchdog / 2;
  Time next_health = started + health_period;
  bool warned_realtime = false;
  int stop_signal = 0;
  HealthSnapshot last;
  while (true) {
    const timespec wait{0, 20 * 1000 * 1000};
    const int sig = sigtimedwait(&signals, nullptr, &wait);
    if (sig == SIGINT || sig == SIGTERM) {
      stop_signal = sig;
      break;
    }
    if (g_stop_requested.load()) break;
    if (p.replay && p.replay->finished()) break;
    const Time now = monotonic_now();
    if (options.run_duration && now - started >= *options.run_duration) break;
    if (now < next_health) continue;
    next_health = now + health_period;
    last = health.sample(now);
    (void)notifier.status(last.one_line());
    // A stalled thread stops the pet, so systemd restarts the process. A silent sensor does not: a
    // restart would not bring it back and would lose the map.
    if (last.all_threads_alive) (void)notifier.watchdog();
    log->debug("{}", last.one_line());
    if (!warned_realtime) {
      bool refused = false;
      for (auto& d : p.decoders) refused = refused || d->realtime_refused();
      for (auto& s : p.live_sources) refused = refused || s->realtime_refused();
      if (refused) {
        log->warn("real-time priorities were refused (no CAP_SYS_NICE / RLIMIT_RTPRIO); running with normal "
                  "scheduling — latency is not bounded");
      }
      warned_realtime = true;
    }
  }

  const Time stopping = monotonic_now();
  (void)notifier.stopping();
  if (stop_signal != 0) log->info("{} received: draining and stopping", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
  p.stop_sources.store(true);
  for (auto& s : p.live_sources) s->join();
  if (p.replay) p.replay->join();
  for (auto& d : p.decoders) d->close_inputs();
  for (auto& d : p.decoders) d->join();
  if (p.mapping) {
    p.mapping->close_inputs();
    p.mapping->join();
  }
  if (p.recorder) {
    p.recorder->close_inputs();
    p.recorder->join();
  }
  const Time stopped = monotonic_now();
  last = health.sample(stopped);

  const nlohmann::json summary = summary_json(p, options, record_path);
  try {
    std::ofstream out(options.output_dir / "summary.json");
    out << summary.dump(2) << "\n";
  } catch (const std::exception& e) {
    log->error("could not write summary.json: {}", e.what());
  }
  Duration recorded;
  if (p.replay) recorded = p.replay->stats().last_log_time - p.replay->stats().first_log_time;
  else recorded = stopping - started;
  if (options.print_summary) print_human_summary(summary, last, stopped - started, recorded);
  log->info("stopped in {:.3f} s after the stop request", (stopped - stopping).to_seconds());
  return 0;
}

}  // namespace cairn::daemon
