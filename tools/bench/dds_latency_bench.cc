// Publish-to-receive latency, delivered rate and loss of cairnd's DDS outlet on loopback, next to the
// raw Cyclone stack doing the same, and the outlet thread's heap allocations per published sample.
//
// One run, two phases, each with its own subscriber *process* (this binary re-executed with
// --subscriber, own participant; so serialisation, the loopback sockets and deserialisation are all real):
//   outlet: DdsOutlet (cairn_daemon) fed the way the pipeline feeds it: a 200 Hz odometry thread calls
//           publish_odometry(), a 10 Hz "mapping" thread calls on_sweep() with a ~2 MB cloud and, when
//           map_wanted() says so (dds.map_points_period_s = 1), on_map() with a ~1 MB voxel map;
//   raw:    the same threads, schedules, clouds and packing (pack_sweep / pack_map), but each thread
//           writes its sample itself through the cairn::idl::dds layer (dds_write, no mailbox, no hop).
// Every sample carries its send time (CLOCK_MONOTONIC, taken just before the producer's call) in
// header.stamp; the subscriber subtracts it from its own CLOCK_MONOTONIC when it takes the sample.
// Only samples stamped inside the measured window count (a warm-up before it covers discovery).
//
// Allocations: malloc/calloc/realloc are interposed in this executable (forwarded to glibc) and counted
// for the outlet's kernel threads (the threads that appear when DdsOutlet::start() runs).
// After the latency window, the outlet is fed one topic at a time and allocations / samples published
// are reported per topic (plus the idle loop's rate). For the raw phase, the producer thread's
// allocations inside write() are counted. Cyclone's own threads (acks, retransmits) are not counted.
// The producer threads' allocations inside each call (publish_odometry / on_sweep, or pack + write for
// raw) are reported too: after warm-up the outlet's hand-over should allocate nothing.
//
// Must run in a network namespace with only lo: tools/bench/dds-latency does that.
// Usage: cairn_bench_dds_latency [--duration S] [--config CYCLONE_XML] [--handover-spin-us US[,US...]]
//                                [--map-stamp-at-call] [--fastdds-subscriber FASTDDS_PEER]
// (one outlet phase per dds.handover_spin_us value, default 0, before the raw phase; with
// --fastdds-subscriber the phases run again against a Fast DDS 2.9 subscriber process, the stand-in for a
// ROS 2 ground station on rmw_fastrtps). /map/points is
// stamped at the start of the mapping tick that offers it, when the map is ready: the raw stack's
// mapping thread reaches its map write only after writing that tick's /points itself, and a stamp at
// that call would leave its wait out (--map-stamp-at-call stamps there anyway, as before 2026-12-25).

#include <fcntl.h>
#include <spawn.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "cairn/core/point_cloud.h"
#include "cairn/core/time.h"
#include "cairn/daemon/dds_outlet.h"
#include "cairn/daemon/point_cloud2_layout.h"
#include "cairn/daemon/profile.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/sequence_view.h"
#include "cairn/idl/dds/topic.h"
#include "cairn/idl/dds/writer.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/PointCloud2.h"

// ---- allocation counting ---------------------------------------------------------------------------
#if !defined(__SANITIZE_ADDRESS__)
#define CAIRN_BENCH_COUNT_ALLOCATIONS 1
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
}
#endif

namespace {
std::atomic<pid_t> g_counted_tid{0};               // the threads whose allocations g_counted_allocations sums
std::atomic<pid_t> g_counted_tid_2{0};             // (the outlet's two: small samples and clouds)
std::atomic<pid_t> g_counted_tid_3{0};
std::atomic<std::uint64_t> g_counted_allocations{0};
thread_local pid_t t_tid = 0;
thread_local std::uint64_t t_allocations = 0;      // every thread's own count (raw producer threads)

inline void count_allocation() {
  ++t_allocations;
  const pid_t watched = g_counted_tid.load(std::memory_order_relaxed);
  if (watched == 0) return;
  if (t_tid == 0) t_tid = static_cast<pid_t>(syscall(SYS_gettid));
  if (t_tid == watched || t_tid == g_counted_tid_2.load(std::memory_order_relaxed) ||
      t_tid == g_counted_tid_3.load(std::memory_order_relaxed)) {
    g_counted_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

#ifdef CAIRN_BENCH_COUNT_ALLOCATIONS
extern "C" {
void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
}
#endif

namespace {

using namespace cairn;
namespace dds = cairn::idl::dds;
namespace fs = std::filesystem;

constexpr std::size_t kSweepPoints = 83334;  // x 24 B = 2.0 MB
constexpr std::size_t kMapPoints = 65536;    // x 16 B = 1.05 MB
constexpr double kOdomHz = 200.0;
constexpr double kSweepHz = 10.0;
constexpr double kMapPeriodS = 1.0;
// /map/points' stamp: the mapping tick's start (when the map was ready; default) or the producer's call
// (which in the raw stack comes only after its own /points write of the same tick).
bool g_map_stamp_at_call = false;
const char* const kTopics[] = {"rt/points", "rt/odom", "rt/map/points"};

std::int64_t stamp_ns(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + t.nanosec;
}
builtin_interfaces_msg_dds__Time_ ros_time(Time t) {
  return {static_cast<std::int32_t>(t.ns() / 1000000000), static_cast<std::uint32_t>(t.ns() % 1000000000)};
}

void sleep_until(Time t) {
  timespec ts{static_cast<time_t>(t.ns() / 1000000000), static_cast<long>(t.ns() % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Nearest-rank percentile, p in (0, 1].
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  const std::size_t k = std::clamp<std::size_t>(rank, 1, v.size()) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// ---- subscriber process ----------------------------------------------------------------------------

struct Received {
  std::vector<std::pair<std::int64_t, std::int64_t>> stamp_and_receive_ns;  // reserved up front
};

template <typename T>
void receive_loop(dds::Reader& reader, Received& out, const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    if (!reader.wait(Duration::milliseconds(50))) continue;
    reader.take_each<T>([&](const T& s) {
      out.stamp_and_receive_ns.emplace_back(stamp_ns(s.header.stamp), monotonic_now().ns());
    });
  }
}

// Prints "ready", collects until a line "window T0 T1" arrives on stdin, then prints one line per topic:
// "<topic> <received> <duplicates> <p50_us> <p99_us> <max_us>" for samples stamped in [T0, T1).
int run_subscriber(const std::string& config) {
  dds::Participant participant(dds::ParticipantOptions{0, config, "/"});
  dds::Topic points(participant, kTopics[0], sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Topic odom(participant, kTopics[1], nav_msgs_msg_dds__Odometry__desc);
  dds::Topic map(participant, kTopics[2], sensor_msgs_msg_dds__PointCloud2__desc);
  // The QoS a ROS 2 subscriber would ask for: sensor_data for clouds, rmw default (depth 10) for
  // odometry, latched for the map.
  dds::Reader points_reader(points, dds::sensor_data_profile());
  dds::Reader odom_reader(odom, dds::default_profile());
  dds::Reader map_reader(map, dds::latched_profile(1));
  Received received[3];
  for (Received& r : received) r.stamp_and_receive_ns.reserve(100000);
  std::atomic<bool> stop{false};
  std::thread t0([&] { receive_loop<sensor_msgs_msg_dds__PointCloud2_>(points_reader, received[0], stop); });
  std::thread t1([&] { receive_loop<nav_msgs_msg_dds__Odometry_>(odom_reader, received[1], stop); });
  std::thread t2([&] { receive_loop<sensor_msgs_msg_dds__PointCloud2_>(map_reader, received[2], stop); });
  std::printf("ready\n");
  std::fflush(stdout);
  std::int64_t w0 = 0, w1 = 0;
  char word[16] = {};
  const bool got = std::scanf("%15s %ld %ld", word, &w0, &w1) == 3;
  stop = true;
  t0.join();
  t1.join();
  t2.join();
  if (!got) return 2;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> latency_us;
    std::set<std::int64_t> stamps;
    std::size_t duplicates = 0;
    for (const auto& [stamp, at] : received[i].stamp_and_receive_ns) {
      if (stamp < w0 || stamp >= w1) continue;
      if (!stamps.insert(stamp).second) {
        ++duplicates;
        continue;
      }
      latency_us.push_back(static_cast<double>(at - stamp) / 1e3);
    }
    const double max_us = latency_us.empty() ? NAN : *std::max_element(latency_us.begin(), latency_us.end());
    std::printf("%s %zu %zu %.1f %.1f %.1f\n", kTopics[i], latency_us.size(), duplicates, percentile(latency_us, 0.5),
                percentile(latency_us, 0.99), max_us);
  }
  std::fflush(stdout);
  return 0;
}

struct TopicResult {
  std::size_t received = 0, duplicates = 0;
  double p50_us = NAN, p99_us = NAN, max_us = NAN;
};

// The subscriber child: this binary (Cyclone), or with `fastdds_peer` set that Fast DDS program
// (tests/integration/dds_interop/fastdds_peer latency-subscriber, same protocol); stdin/stdout are pipes.
class SubscriberProcess {
 public:
  SubscriberProcess(const std::string& config, const std::string& fastdds_peer) {
    int to_child[2], from_child[2];
    if (pipe2(to_child, O_CLOEXEC) != 0 || pipe2(from_child, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, to_child[0], 0);
    posix_spawn_file_actions_adddup2(&actions, from_child[1], 1);
    std::string self = fs::read_symlink("/proc/self/exe").string();
    std::vector<std::string> args{self, "--subscriber", "--config", config};
    if (!fastdds_peer.empty()) args = {fastdds_peer, "latency-subscriber"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, args[0].c_str(), &actions, nullptr, argv.data(), environ) != 0) {
      throw std::runtime_error("cannot start the subscriber process");
    }
    posix_spawn_file_actions_destroy(&actions);
    close(to_child[0]);
    close(from_child[1]);
    to_ = fdopen(to_child[1], "w");
    from_ = fdopen(from_child[0], "r");
    if (line() != "ready") throw std::runtime_error("subscriber did not start");
  }
  ~SubscriberProcess() {
    if (to_ != nullptr) std::fclose(to_);
    if (from_ != nullptr) std::fclose(from_);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
  }
  SubscriberProcess(const SubscriberProcess&) = delete;
  SubscriberProcess& operator=(const SubscriberProcess&) = delete;

  std::map<std::string, TopicResult> finish(Time w0, Time w1) {
    std::fprintf(to_, "window %ld %ld\n", w0.ns(), w1.ns());
    std::fflush(to_);
    std::map<std::string, TopicResult> out;
    for (int i = 0; i < 3; ++i) {
      std::istringstream in(line());
      std::string topic;
      TopicResult r;
      in >> topic >> r.received >> r.duplicates >> r.p50_us >> r.p99_us >> r.max_us;
      out[topic] = r;
    }
    return out;
  }

 private:
  std::string line() {
    char* buf = nullptr;
    std::size_t n = 0;
    const ssize_t got = getline(&buf, &n, from_);
    std::string s = got > 0 ? std::string(buf, static_cast<std::size_t>(got)) : std::string();
    std::free(buf);
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  }
  pid_t pid_ = -1;
  std::FILE* to_ = nullptr;
  std::FILE* from_ = nullptr;
};

// ---- producers -------------------------------------------------------------------------------------

struct Workload {
  PointCloud sweep;
  mapping::VoxelPointCloudAccumulator map{mapping::VoxelAccumulatorOptions{}};
  daemon::OdometrySample odom;

  Workload() {
    sweep.frame_id = "velodyne";
    sweep.reserve(kSweepPoints);
    for (std::size_t i = 0; i < kSweepPoints; ++i) {
      const float a = static_cast<float>(i) * 0.001f;
      sweep.push_back({10.0f * std::cos(a), 10.0f * std::sin(a), 0.001f * static_cast<float>(i % 1000)},
                      static_cast<std::int64_t>(i) * 1000, 1.0f, static_cast<std::uint16_t>(i % 16));
    }
    PointCloud grid;  // 256 x 256 points 10 cm apart: one voxel each
    grid.reserve(kMapPoints);
    for (std::size_t i = 0; i < kMapPoints; ++i) {
      grid.push_back({1.0f + 0.1f * static_cast<float>(i % 256), 0.1f * static_cast<float>(i / 256), 0.0f}, 0, 1.0f, 0);
    }
    map.insert(grid, Rigid3d());
    odom.pose_covariance[0] = 0.01;
  }
};

// What a phase's producers call; each member is called from one thread only.
struct Sink {
  std::function<void(const daemon::OdometrySample&)> odometry;  // odometry thread
  std::function<void(const PointCloud&)> sweep;         // mapping thread
  std::function<bool(Time)> map_wanted;                  // mapping thread
  std::function<void(const mapping::VoxelPointCloudAccumulator&, Time)> map;
};

struct ProducerFigures {
  std::uint64_t odom = 0, sweeps = 0, maps = 0;     // calls made
  std::vector<double> odom_call_us, sweep_call_us;  // duration of each call
  std::uint64_t odom_call_allocations = 0, sweep_call_allocations = 0;  // heap allocations inside them
};

// Runs the 200 Hz odometry thread and the 10 Hz mapping thread for `duration`; `which` selects the
// topics (bit 0 odom, 1 sweeps, 2 map).
ProducerFigures produce(Workload& w, Sink& sink, Duration duration, unsigned which) {
  ProducerFigures f;
  f.odom_call_us.reserve(static_cast<std::size_t>(duration.to_seconds() * kOdomHz) + 16);
  f.sweep_call_us.reserve(static_cast<std::size_t>(duration.to_seconds() * kSweepHz) + 16);
  const Time start = monotonic_now();
  const Time end = start + duration;
  std::thread odometry([&] {
    if ((which & 1u) == 0) return;
    daemon::OdometrySample s = w.odom;
    for (std::uint64_t k = 0;; ++k) {
      const Time due = start + Duration::seconds(static_cast<double>(k) / kOdomHz);
      if (due >= end) break;
      sleep_until(due);
      s.T_odom_base = Rigid3d(Eigen::Vector3d(0.001 * static_cast<double>(k), 0, 0), Eigen::Quaterniond::Identity());
      const std::uint64_t allocations = t_allocations;
      s.stamp = monotonic_now();
      sink.odometry(s);
      f.odom_call_us.push_back((monotonic_now() - s.stamp).to_seconds() * 1e6);
      f.odom_call_allocations += t_allocations - allocations;
      ++f.odom;
    }
  });
  std::thread mapping([&] {
    if ((which & 6u) == 0) return;
    for (std::uint64_t k = 0;; ++k) {
      const Time due = start + Duration::seconds(static_cast<double>(k) / kSweepHz);
      if (due >= end) break;
      sleep_until(due);
      const Time tick = monotonic_now();
      if ((which & 2u) != 0) {
        const std::uint64_t allocations = t_allocations;
        w.sweep.frame_time = monotonic_now();
        sink.sweep(w.sweep);
        f.sweep_call_us.push_back((monotonic_now() - w.sweep.frame_time).to_seconds() * 1e6);
        f.sweep_call_allocations += t_allocations - allocations;
        ++f.sweeps;
      }
      if ((which & 4u) != 0 && sink.map_wanted(monotonic_now())) {
        sink.map(w.map, g_map_stamp_at_call ? monotonic_now() : tick);
        ++f.maps;
      }
    }
  });
  odometry.join();
  mapping.join();
  return f;
}

std::set<pid_t> thread_ids() {
  std::set<pid_t> ids;
  for (const auto& e : fs::directory_iterator("/proc/self/task")) ids.insert(std::stoi(e.path().filename().string()));
  return ids;
}

struct Row {
  std::string phase, topic;
  std::uint64_t offered = 0, published = 0;
  TopicResult rx;
  double window_s = 0;
  double call_p50_us = NAN, call_p99_us = NAN, call_max_us = NAN;
  std::optional<double> allocations_per_sample;
  std::optional<double> call_allocations;  // per producer call
};

void print_table(const std::vector<Row>& rows) {
  std::printf("| stack | topic | offered | published | received | DDS loss | rate Hz | p50 ms | p99 ms | max ms | "
              "producer call p50 / p99 / max us | allocs/call (producer) | allocs/sample (publishing thread) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    const long loss = static_cast<long>(r.published) - static_cast<long>(r.rx.received);
    std::printf("| %s | %s | %lu | %lu | %zu | %ld (%.1f%%) | %.1f | %.3f | %.3f | %.2f | %s | %s | %s |\n", r.phase.c_str(),
                r.topic.c_str(), r.offered, r.published, r.rx.received, loss,
                r.published > 0 ? 100.0 * static_cast<double>(loss) / static_cast<double>(r.published) : 0.0,
                static_cast<double>(r.rx.received) / r.window_s, r.rx.p50_us / 1e3, r.rx.p99_us / 1e3,
                r.rx.max_us / 1e3,
                std::isnan(r.call_p99_us) ? "-" : fmt::format("{:.0f} / {:.0f} / {:.0f}", r.call_p50_us, r.call_p99_us, r.call_max_us).c_str(),
                r.call_allocations ? fmt::format("{:.2f}", *r.call_allocations).c_str() : "-",
                r.allocations_per_sample ? fmt::format("{:.1f}", *r.allocations_per_sample).c_str() : "-");
  }
}

double p50_of(const std::vector<double>& v) { return percentile(v, 0.5); }
double p99_of(const std::vector<double>& v) { return percentile(v, 0.99); }
std::optional<double> per_call(std::uint64_t allocations, std::uint64_t calls) {
#ifdef CAIRN_BENCH_COUNT_ALLOCATIONS
  if (calls > 0) return static_cast<double>(allocations) / static_cast<double>(calls);
#endif
  return std::nullopt;
}
double max_of(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

void run_outlet_phase(Workload& w, const std::string& config_file, const std::string& fastdds_peer, Duration window,
                      double handover_spin_us, std::vector<Row>& rows) {
  SubscriberProcess subscriber("file://" + config_file, fastdds_peer);
  daemon::RobotProfile profile;
  profile.name = "dds-latency-bench";
  profile.dds.enabled = true;
  profile.dds.config_file = config_file;
  profile.dds.map_points_period_s = kMapPeriodS;
  profile.dds.handover_spin_us = handover_spin_us;
  daemon::DdsOutlet outlet(profile, {});
  const std::string stack = (handover_spin_us > 0.0 ? fmt::format("outlet, spin {:.0f} us", handover_spin_us) : "outlet") +
                            (fastdds_peer.empty() ? "" : " → Fast DDS");
  const std::set<pid_t> before = thread_ids();
  outlet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<pid_t> started;
  for (pid_t id : thread_ids()) {
    if (before.count(id) == 0) started.push_back(id);
  }
  Sink sink{[&](const daemon::OdometrySample& s) { outlet.publish_odometry(s); },
            [&](const PointCloud& c) { outlet.on_sweep(c); }, [&](Time now) { return outlet.map_wanted(now); },
            [&](const mapping::VoxelPointCloudAccumulator& m, Time t) { outlet.on_map(m, t); }};
  produce(w, sink, Duration::seconds(3.0), 7u);  // discovery, lazily created writers, buffers at size
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const daemon::DdsOutletStats s0 = outlet.stats();
  const Time w0 = monotonic_now();
  ProducerFigures f = produce(w, sink, window, 7u);
  const Time w1 = monotonic_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const daemon::DdsOutletStats s1 = outlet.stats();

  // Allocations of the outlet thread, one topic at a time.
  std::optional<double> per_sample[3];
  double idle_per_s = NAN;
  if (!started.empty() && started.size() <= 3) {
#ifdef CAIRN_BENCH_COUNT_ALLOCATIONS
    g_counted_tid_2 = started.size() > 1 ? started[1] : started.front();
    g_counted_tid_3 = started.back();
    g_counted_tid = started.front();
    const auto measure = [&](unsigned which, double seconds, auto published) -> double {
      const daemon::DdsOutletStats a = outlet.stats();
      const std::uint64_t allocs0 = g_counted_allocations.load();
      produce(w, sink, Duration::seconds(seconds), which);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const std::uint64_t n = published(outlet.stats()) - published(a);
      return n == 0 ? NAN : static_cast<double>(g_counted_allocations.load() - allocs0) / static_cast<double>(n);
    };
    {
      const std::uint64_t a0 = g_counted_allocations.load();
      std::this_thread::sleep_for(std::chrono::seconds(2));
      idle_per_s = static_cast<double>(g_counted_allocations.load() - a0) / 2.0;
    }
    per_sample[1] = measure(1u, 3.0, [](const daemon::DdsOutletStats& s) { return s.odometry_published; });
    per_sample[0] = measure(2u, 3.0, [](const daemon::DdsOutletStats& s) { return s.sweeps_published; });
    per_sample[2] = measure(4u, 5.0, [](const daemon::DdsOutletStats& s) { return s.maps_published; });
    g_counted_tid = 0;
    g_counted_tid_2 = 0;
    g_counted_tid_3 = 0;
#endif
  } else {
    std::fprintf(stderr, "dds-latency: %zu threads appeared at DdsOutlet::start(); allocations not attributed\n",
                 started.size());
  }
  outlet.stop();
  std::map<std::string, TopicResult> rx = subscriber.finish(w0, w1);
  const double ws = (w1 - w0).to_seconds();
  rows.push_back({stack, "/points", f.sweeps, s1.sweeps_published - s0.sweeps_published, rx["rt/points"], ws,
                  p50_of(f.sweep_call_us), p99_of(f.sweep_call_us), max_of(f.sweep_call_us), per_sample[0],
                  per_call(f.sweep_call_allocations, f.sweeps)});
  rows.push_back({stack, "/odom", f.odom, s1.odometry_published - s0.odometry_published, rx["rt/odom"], ws,
                  p50_of(f.odom_call_us), p99_of(f.odom_call_us), max_of(f.odom_call_us), per_sample[1],
                  per_call(f.odom_call_allocations, f.odom)});
  rows.push_back({stack, "/map/points", f.maps, s1.maps_published - s0.maps_published, rx["rt/map/points"], ws,
                  NAN, NAN, NAN, per_sample[2], std::nullopt});
  std::printf("outlet thread idle loop: %.1f allocations/s; write errors %lu\n", idle_per_s, s1.write_errors);
}

void run_raw_phase(Workload& w, const std::string& config_file, const std::string& fastdds_peer, Duration window,
                   std::vector<Row>& rows) {
  SubscriberProcess subscriber("file://" + config_file, fastdds_peer);
  const std::string stack = std::string("raw Cyclone") + (fastdds_peer.empty() ? "" : " → Fast DDS");
  dds::Participant participant(dds::ParticipantOptions{0, "file://" + config_file, "/"});
  dds::Topic points(participant, kTopics[0], sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Topic odom(participant, kTopics[1], nav_msgs_msg_dds__Odometry__desc);
  dds::Topic map(participant, kTopics[2], sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Writer points_writer(points, dds::sensor_data_profile());
  dds::Writer odom_writer(odom, dds::default_profile());
  dds::QosSettings map_qos = dds::latched_profile(1);
  map_qos.max_blocking = Duration::milliseconds(100);
  dds::Writer map_writer(map, map_qos);

  std::vector<std::string> names;
  const auto fields_of = [&names](const auto& layout) {
    std::vector<sensor_msgs_msg_dds__PointField_> fields;
    for (const daemon::PointFieldLayout& l : layout) names.emplace_back(l.name);
    for (std::size_t i = 0; i < std::size(layout); ++i) {
      fields.push_back({dds::string_view_of(names[names.size() - std::size(layout) + i]), layout[i].offset,
                        layout[i].datatype, layout[i].count});
    }
    return fields;
  };
  names.reserve(16);
  std::vector<sensor_msgs_msg_dds__PointField_> sweep_fields = fields_of(daemon::kSweepFields);
  std::vector<sensor_msgs_msg_dds__PointField_> map_fields = fields_of(daemon::kMapFields);
  std::vector<std::uint8_t> sweep_bytes, map_bytes;
  const std::string odom_frame = "odom", base_frame = "base_link", map_frame = "map";
  std::uint64_t published[3] = {0, 0, 0}, allocations[3] = {0, 0, 0}, errors = 0;
  const auto write_cloud = [&](dds::Writer& writer, const std::string& frame, Time stamp, std::uint32_t step,
                               std::vector<sensor_msgs_msg_dds__PointField_>& fields,
                               std::vector<std::uint8_t>& bytes, int index) {
    sensor_msgs_msg_dds__PointCloud2_ msg{};
    msg.header.stamp = ros_time(stamp);
    msg.header.frame_id = dds::string_view_of(frame);
    msg.height = 1;
    msg.width = static_cast<std::uint32_t>(bytes.size() / step);
    dds::point_at(msg.fields, fields.data(), fields.size());
    msg.point_step = step;
    msg.row_step = static_cast<std::uint32_t>(bytes.size());
    dds::point_at(msg.data, bytes.data(), bytes.size());
    msg.is_dense = true;
    const std::uint64_t a0 = t_allocations;
    if (!writer.write(msg).ok()) ++errors;
    allocations[index] += t_allocations - a0;
    ++published[index];
  };
  Time next_map;
  Sink sink{[&](const daemon::OdometrySample& s) {
              nav_msgs_msg_dds__Odometry_ msg{};
              msg.header.stamp = ros_time(s.stamp);
              msg.header.frame_id = dds::string_view_of(odom_frame);
              msg.child_frame_id = dds::string_view_of(base_frame);
              msg.pose.pose.position = {s.T_odom_base.translation().x(), 0.0, 0.0};
              msg.pose.pose.orientation = {0.0, 0.0, 0.0, 1.0};
              std::copy(s.pose_covariance.begin(), s.pose_covariance.end(), msg.pose.covariance);
              const std::uint64_t a0 = t_allocations;
              if (!odom_writer.write(msg).ok()) ++errors;
              allocations[1] += t_allocations - a0;
              ++published[1];
            },
            [&](const PointCloud& c) {
              daemon::pack_sweep(c, sweep_bytes);
              write_cloud(points_writer, c.frame_id, c.frame_time, daemon::kSweepPointStep, sweep_fields, sweep_bytes, 0);
            },
            [&](Time now) {  // the outlet's throttle, same rule
              if (now < next_map) return false;
              next_map = now + Duration::seconds(kMapPeriodS);
              return true;
            },
            [&](const mapping::VoxelPointCloudAccumulator& m, Time t) {
              daemon::pack_map(m, map_bytes);
              write_cloud(map_writer, map_frame, t, daemon::kMapPointStep, map_fields, map_bytes, 2);
            }};
  produce(w, sink, Duration::seconds(3.0), 7u);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::uint64_t p0[3] = {published[0], published[1], published[2]};
  const std::uint64_t a0[3] = {allocations[0], allocations[1], allocations[2]};
  const Time w0 = monotonic_now();
  ProducerFigures f = produce(w, sink, window, 7u);
  const Time w1 = monotonic_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::map<std::string, TopicResult> rx = subscriber.finish(w0, w1);
  const double ws = (w1 - w0).to_seconds();
  const auto per = [&](int i) -> std::optional<double> {
#ifdef CAIRN_BENCH_COUNT_ALLOCATIONS
    const std::uint64_t n = published[i] - p0[i];
    if (n > 0) return static_cast<double>(allocations[i] - a0[i]) / static_cast<double>(n);
#endif
    return std::nullopt;
  };
  rows.push_back({stack, "/points", f.sweeps, published[0] - p0[0], rx["rt/points"], ws, p50_of(f.sweep_call_us),
                  p99_of(f.sweep_call_us), max_of(f.sweep_call_us), per(0), per_call(f.sweep_call_allocations, f.sweeps)});
  rows.push_back({stack, "/odom", f.odom, published[1] - p0[1], rx["rt/odom"], ws, p50_of(f.odom_call_us),
                  p99_of(f.odom_call_us), max_of(f.odom_call_us), per(1), per_call(f.odom_call_allocations, f.odom)});
  rows.push_back({stack, "/map/points", f.maps, published[2] - p0[2], rx["rt/map/points"], ws, NAN, NAN, NAN,
                  per(2), std::nullopt});
  std::printf("raw phase write errors %lu\n", errors);
}

bool only_loopback() {
  for (const auto& e : fs::directory_iterator("/sys/class/net")) {
    if (e.path().filename() != "lo") return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config;
#ifdef CAIRN_SOURCE_DIR
  config = std::string(CAIRN_SOURCE_DIR) + "/config/dds/cyclonedds-loopback.xml";
#endif
  double duration_s = 20.0;
  bool subscriber = false;
  std::vector<double> handover_spins_us{0.0};
  std::string fastdds_peer;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--subscriber") {
      subscriber = true;
    } else if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else if (a == "--handover-spin-us" && i + 1 < argc) {
      handover_spins_us.clear();
      std::string list = argv[++i];
      for (std::size_t from = 0; from <= list.size();) {
        const std::size_t comma = std::min(list.find(',', from), list.size());
        handover_spins_us.push_back(std::atof(list.substr(from, comma - from).c_str()));
        from = comma + 1;
      }
    } else if (a == "--fastdds-subscriber" && i + 1 < argc) {
      fastdds_peer = argv[++i];
    } else if (a == "--map-stamp-at-call") {
      g_map_stamp_at_call = true;
    } else if (a == "--duration" && i + 1 < argc) {
      duration_s = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--duration S] [--config CYCLONE_XML] [--handover-spin-us US[,US...]] "
                   "[--map-stamp-at-call] [--fastdds-subscriber FASTDDS_PEER]\n",
                   argv[0]);
      return 2;
    }
  }
  if (subscriber) return run_subscriber(config);
  if (!only_loopback()) {
    std::fprintf(stderr, "dds-latency: refusing to start DDS outside a namespace with only lo (use tools/bench/dds-latency)\n");
    return 2;
  }
  config = fs::absolute(config).string();
  Workload workload;
  std::vector<Row> rows;
  const Duration window = Duration::seconds(duration_s);
  std::printf("# %.0f s window per stack; /points %zu points (%zu B), /map/points %zu points (%zu B), /odom %.0f Hz\n",
              duration_s, kSweepPoints, kSweepPoints * daemon::kSweepPointStep, kMapPoints,
              kMapPoints * daemon::kMapPointStep, kOdomHz);
  std::vector<std::string> peers{""};  // "": the Cyclone subscriber (this binary)
  if (!fastdds_peer.empty()) peers.push_back(fastdds_peer);
  for (const std::string& peer : peers) {
    for (const double spin_us : handover_spins_us) run_outlet_phase(workload, config, peer, window, spin_us, rows);
    run_raw_phase(workload, config, peer, window, rows);
  }
  print_table(rows);
  return 0;
}
