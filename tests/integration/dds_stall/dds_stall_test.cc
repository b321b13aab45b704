// A stalled subscriber must never make the pipeline wait (dds_outlet.h: producers hand over through a
// LatestValueMailbox and return; only the outlet thread writes).
//
// A subscriber *process* (this binary with --stalled-subscriber) matches RELIABLE KEEP_ALL rt/odom,
// rt/points and a control topic, then is SIGSTOPped for 8 s (below Cyclone's 10 s default lease, so the
// publishers keep it matched and its missing acknowledgements hold their history), SIGCONTed, and
// finally SIGKILLed (vanishes). Meanwhile a 200 Hz producer thread calls publish_odometry() and a 10 Hz
// one calls on_sweep(), each call timed. Checked:
//  - the control: a RELIABLE KEEP_ALL writer of 2 MB samples in the same process, written directly (what a
//    producer thread writing DDS itself would do), does block for its max_blocking (100 ms) during the
//    stall and not before it. So the stall is real; if the outlet's producers waited on the subscriber
//    anywhere, their calls would sleep;
//  - publish_odometry() and on_sweep() never sleep (no voluntary context switch inside the call: they
//    never wait on anything) and stay below 5 ms p99 / 50 ms max (see kCallP99Us), before, during and
//    after the stall;
//  - the outlet thread keeps beating (heartbeat never older than 500 ms), keeps publishing /odom (>= 80 %
//    of the 200 Hz offered: one 10 ms wait per write would halve that) and no write times out;
//  - the subscriber receives /odom again after it resumes.
// ctest runs this inside tests/netns-run (only lo); the test skips elsewhere.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../../support/loopback_namespace.h"
#include "cairn/core/point_cloud.h"
#include "cairn/core/time.h"
#include "cairn/daemon/dds_outlet.h"
#include "cairn/daemon/profile.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/sequence_view.h"
#include "cairn/idl/dds/topic.h"
#include "cairn/idl/dds/writer.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/PointCloud2.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
namespace dds = cairn::idl::dds;
using namespace std::chrono_literals;

const std::string kLoopbackConfig = "file://" CAIRN_SOURCE_DIR "/config/dds/cyclonedds-loopback.xml";
const char* const kProbeTopic = "rt/cairn_test/stall_probe";
constexpr std::size_t kSweepPoints = 10000;     // 240 kB as PointCloud2; packing takes ~0.1 ms
constexpr std::size_t kProbeBytes = 2000000;    // 4 unacknowledged samples exceed WhcHigh (8 MB)
const Duration kProbeMaxBlocking = Duration::milliseconds(100);
// Wall-clock bounds on each producer call. Unloaded, publish_odometry() is ~10-150 us p99 and on_sweep()
// (which packs the cloud) ~0.1-0.6 ms; but on a shared 2-core machine preemption alone gave 3.8 ms for
// on_sweep and 12 ms for publish_odometry without any waiting (no voluntary switch). So the bounds are
// loose, and the strict check is that no call ever went to sleep; a wait on this subscriber costs a
// KEEP_ALL writer its whole max_blocking (100 ms, checked by the control), far above kCallMaxUs.
constexpr double kCallP99Us = 5000.0;
constexpr double kCallMaxUs = 50000.0;

dds::QosSettings reliable_keep_all(Duration max_blocking) {
  dds::QosSettings q = dds::default_profile();
  q.history = dds::History::kKeepAll;
  q.max_blocking = max_blocking;
  return q;
}

// ---- the subscriber process -----------------------------------------------------------------------

// Prints "ready", then every 50 ms "<odom> <points> <probe>": the samples taken so far.
int run_stalled_subscriber() {
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a crashed test
  dds::Participant participant(dds::ParticipantOptions{0, kLoopbackConfig, "/"});
  dds::Topic odom(participant, "rt/odom", nav_msgs_msg_dds__Odometry__desc);
  dds::Topic points(participant, "rt/points", sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Topic probe(participant, kProbeTopic, sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Reader odom_reader(odom, reliable_keep_all(Duration::milliseconds(10)));
  dds::Reader points_reader(points, dds::sensor_data_profile());
  dds::Reader probe_reader(probe, reliable_keep_all(Duration::milliseconds(10)));
  std::printf("ready\n");
  std::fflush(stdout);
  std::uint64_t n_odom = 0, n_points = 0, n_probe = 0;
  while (true) {
    odom_reader.wait(Duration::milliseconds(50));
    n_odom += odom_reader.take_each<nav_msgs_msg_dds__Odometry_>([](const auto&) {});
    n_points += points_reader.take_each<sensor_msgs_msg_dds__PointCloud2_>([](const auto&) {});
    n_probe += probe_reader.take_each<sensor_msgs_msg_dds__PointCloud2_>([](const auto&) {});
    std::printf("%lu %lu %lu\n", n_odom, n_points, n_probe);
    std::fflush(stdout);
  }
}

struct SubscriberCounts {
  std::uint64_t odom = 0, points = 0, probe = 0;
};

// The subscriber child; a thread keeps its newest counts.
class SubscriberProcess {
 public:
  SubscriberProcess() {
    int from_child[2];
    if (pipe2(from_child, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, from_child[1], 1);
    std::string self = fs::read_symlink("/proc/self/exe").string();
    std::string flag = "--stalled-subscriber";
    char* argv[] = {self.data(), flag.data(), nullptr};
    const int rc = posix_spawn(&pid_, self.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(from_child[1]);
    if (rc != 0) throw std::runtime_error("cannot start the subscriber");
    from_ = fdopen(from_child[0], "r");
    reader_ = std::thread([this] {
      char line[256];
      while (std::fgets(line, sizeof line, from_) != nullptr) {
        SubscriberCounts c;
        if (std::sscanf(line, "%lu %lu %lu", &c.odom, &c.points, &c.probe) == 3) {
          const std::lock_guard lock(mutex_);
          counts_ = c;
        } else if (std::string(line) == "ready\n") {
          ready_ = true;
        }
      }
    });
  }
  ~SubscriberProcess() {
    signal(SIGKILL);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
    reader_.join();
    std::fclose(from_);
  }
  SubscriberProcess(const SubscriberProcess&) = delete;
  SubscriberProcess& operator=(const SubscriberProcess&) = delete;

  void signal(int s) const { kill(pid_, s); }
  bool ready() const { return ready_; }
  SubscriberCounts counts() {
    const std::lock_guard lock(mutex_);
    return counts_;
  }

 private:
  pid_t pid_ = -1;
  std::FILE* from_ = nullptr;
  std::thread reader_;
  std::mutex mutex_;
  SubscriberCounts counts_;
  std::atomic<bool> ready_{false};
};

// ---- the publishing side ---------------------------------------------------------------------------

struct TimedCall {
  Time at;
  double us = 0;
  bool ok = true;
  long slept = 0;  // voluntary context switches during the call: the thread went to sleep (waited)
};

// This thread's voluntary context switches so far. Preemption (load) shows as involuntary ones only, so
// this tells waiting apart from being descheduled.
long voluntary_switches() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_nvcsw;
}

struct Summary {
  std::size_t n = 0;
  double p99_us = 0, max_us = 0;
  long slept = 0;  // calls that went to sleep
};

Summary summarize(const std::vector<TimedCall>& calls, Time from, Time to) {
  std::vector<double> us;
  Summary s;
  for (const TimedCall& c : calls) {
    if (c.at < from || c.at >= to) continue;
    us.push_back(c.us);
    if (c.slept > 0) ++s.slept;
  }
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  s.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(us.size()))) - 1)];
  s.max_us = us.back();
  return s;
}

void sleep_until(Time t) { std::this_thread::sleep_for(std::chrono::nanoseconds(std::max<std::int64_t>(0, (t - monotonic_now()).ns()))); }

TEST(DdsStall, StalledSubscriberNeverMakesThePipelineWait) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SubscriberProcess subscriber;
  for (int i = 0; i < 100 && !subscriber.ready(); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(subscriber.ready());

  daemon::RobotProfile profile;
  profile.name = "dds-stall-test";
  profile.dds.enabled = true;
  profile.dds.config_file = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-loopback.xml";
  profile.dds.map_points_period_s = 0.0;
  daemon::DdsOutlet outlet(profile, {});
  outlet.start();

  // The control: a producer writing DDS itself, with the history a "never lose a sample" design needs.
  dds::Participant control_participant(dds::ParticipantOptions{0, kLoopbackConfig, "/"});
  dds::Topic probe_topic(control_participant, kProbeTopic, sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Writer probe_writer(probe_topic, reliable_keep_all(kProbeMaxBlocking));
  std::vector<std::uint8_t> probe_bytes(kProbeBytes, 0x5a);
  const std::string probe_frame = "probe";

  PointCloud sweep;
  sweep.frame_id = "velodyne";
  sweep.reserve(kSweepPoints);
  for (std::size_t i = 0; i < kSweepPoints; ++i) {
    sweep.push_back({static_cast<float>(i % 100), static_cast<float>(i / 100), 1.0f}, 0, 1.0f, 0);
  }

  const Time t0 = monotonic_now();
  const Time stall_from = t0 + Duration::seconds(3.0);
  const Time stall_to = stall_from + Duration::seconds(8.0);
  const Time vanish_at = stall_to + Duration::seconds(3.0);
  const Time end = vanish_at + Duration::seconds(1.5);

  std::vector<TimedCall> odom_calls, sweep_calls, probe_writes;
  odom_calls.reserve(4000);
  sweep_calls.reserve(200);
  probe_writes.reserve(200);
  std::atomic<std::int64_t> max_heartbeat_age_ns{0};
  std::atomic<bool> done{false};
  std::thread odometry([&] {
    daemon::OdometrySample s;
    for (int k = 0;; ++k) {
      const Time due = t0 + Duration::seconds(k / 200.0);
      if (due >= end) break;
      sleep_until(due);
      s.T_odom_base = Rigid3d(Eigen::Vector3d(0.001 * k, 0.0, 0.0), Eigen::Quaterniond::Identity());
      const long slept = voluntary_switches();
      s.stamp = monotonic_now();
      outlet.publish_odometry(s);
      const Time returned = monotonic_now();
      odom_calls.push_back({s.stamp, (returned - s.stamp).to_seconds() * 1e6, true, voluntary_switches() - slept});
    }
  });
  std::thread mapping([&] {
    for (int k = 0;; ++k) {
      const Time due = t0 + Duration::seconds(k / 10.0);
      if (due >= end) break;
      sleep_until(due);
      const long slept = voluntary_switches();
      sweep.frame_time = monotonic_now();
      outlet.on_sweep(sweep);
      const Time returned = monotonic_now();
      sweep_calls.push_back({sweep.frame_time, (returned - sweep.frame_time).to_seconds() * 1e6, true,
                             voluntary_switches() - slept});
    }
  });
  std::thread control([&] {
    for (int k = 0;; ++k) {
      const Time due = t0 + Duration::seconds(k / 5.0);
      if (due >= stall_to) break;
      sleep_until(due);
      sensor_msgs_msg_dds__PointCloud2_ msg{};
      msg.header.frame_id = dds::string_view_of(probe_frame);
      msg.height = 1;
      dds::point_at(msg.data, probe_bytes.data(), probe_bytes.size());
      const Time at = monotonic_now();
      const bool ok = probe_writer.write(msg).ok();
      probe_writes.push_back({at, (monotonic_now() - at).to_seconds() * 1e6, ok});
    }
  });
  std::thread heartbeat([&] {
    while (!done) {
      const std::int64_t age = (monotonic_now() - outlet.metrics().last_heartbeat()).ns();
      if (age > max_heartbeat_age_ns) max_heartbeat_age_ns = age;
      std::this_thread::sleep_for(5ms);
    }
  });

  sleep_until(stall_from);
  const SubscriberCounts before = subscriber.counts();
  const daemon::DdsOutletStats stats_before = outlet.stats();
  subscriber.signal(SIGSTOP);
  sleep_until(stall_to);
  const daemon::DdsOutletStats stats_stalled = outlet.stats();
  subscriber.signal(SIGCONT);
  const SubscriberCounts at_resume = subscriber.counts();
  sleep_until(vanish_at);
  const SubscriberCounts after = subscriber.counts();
  subscriber.signal(SIGKILL);
  odometry.join();
  mapping.join();
  control.join();
  done = true;
  heartbeat.join();
  outlet.stop();

  // The subscriber had matched before the stall and resumed after it.
  EXPECT_GT(before.odom, 100u);
  EXPECT_GT(before.points, 0u);
  EXPECT_GT(before.probe, 0u);
  EXPECT_GT(after.odom, at_resume.odom + 200) << "no /odom after the subscriber resumed";

  // The stall was real: the direct KEEP_ALL writer waited out its max_blocking (or failed) during it,
  // and not before it.
  std::size_t blocked_in_stall = 0;
  for (const TimedCall& w : probe_writes) {
    const bool blocked = !w.ok || w.us >= 0.8 * kProbeMaxBlocking.to_seconds() * 1e6;
    if (w.at < stall_from) {
      EXPECT_FALSE(blocked) << "direct write at " << (w.at - t0).to_seconds() << " s took " << w.us << " us";
    }
    if (w.at >= stall_from && blocked) ++blocked_in_stall;
  }
  std::printf("direct KEEP_ALL writes: %zu before the stall, %zu blocked or failed during it\n",
              static_cast<std::size_t>(std::count_if(probe_writes.begin(), probe_writes.end(),
                                                     [&](const TimedCall& w) { return w.at < stall_from; })),
              blocked_in_stall);
  EXPECT_GE(blocked_in_stall, 10u) << "the stalled subscriber never pushed back on a KEEP_ALL writer";

  // The producers never waited, before, during or after the stall.
  const struct {
    const char* what;
    Time from, to;
  } windows[] = {{"before", t0 + Duration::seconds(1.0), stall_from},  // after the mailboxes' first fill
                 {"stalled", stall_from, stall_to},
                 {"after", stall_to, end}};
  for (const auto& w : windows) {
    const Summary odom = summarize(odom_calls, w.from, w.to);
    const Summary sweeps = summarize(sweep_calls, w.from, w.to);
    std::printf("%-8s publish_odometry n=%zu p99 %.0f us max %.0f us slept %ld; on_sweep n=%zu p99 %.0f us max %.0f us "
                "slept %ld\n",
                w.what, odom.n, odom.p99_us, odom.max_us, odom.slept, sweeps.n, sweeps.p99_us, sweeps.max_us, sweeps.slept);
    EXPECT_EQ(odom.slept, 0) << w.what;
    EXPECT_EQ(sweeps.slept, 0) << w.what;
    EXPECT_GT(odom.n, 100u) << w.what;
    EXPECT_GT(sweeps.n, 10u) << w.what;
    EXPECT_LT(odom.p99_us, kCallP99Us) << w.what;
    EXPECT_LT(sweeps.p99_us, kCallP99Us) << w.what;
    EXPECT_LT(odom.max_us, kCallMaxUs) << w.what;
    EXPECT_LT(sweeps.max_us, kCallMaxUs) << w.what;
  }

  // The outlet thread kept beating and publishing through the stall.
  std::printf("outlet: max heartbeat age %.1f ms; /odom published during the stall %lu; write errors %lu\n",
              static_cast<double>(max_heartbeat_age_ns.load()) / 1e6,
              stats_stalled.odometry_published - stats_before.odometry_published, outlet.stats().write_errors);
  EXPECT_LT(max_heartbeat_age_ns.load(), Duration::milliseconds(500).ns());
  // A write that timed out would mean the outlet thread itself waited max_blocking on the subscriber.
  EXPECT_EQ(outlet.stats().write_errors, 0u);
  EXPECT_GT(stats_stalled.odometry_published - stats_before.odometry_published, 8u * 200u * 8u / 10u);
}

}  // namespace
}  // namespace cairn::testing

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--stalled-subscriber") return cairn::testing::run_stalled_subscriber();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
