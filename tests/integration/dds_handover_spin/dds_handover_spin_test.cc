// dds.handover_spin_us (dds_outlet.h): the outlet thread learns the period of the /odom hand-overs and
// polls around each predicted one, so many hand-overs are found while polling (no futex wake-up); it
// polls only around them, and stops a few periods after the producer went quiet. Every sample still
// reaches a subscriber. ctest runs this inside tests/netns-run (only lo); the test skips elsewhere.

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../../support/loopback_namespace.h"
#include "cairn/core/time.h"
#include "cairn/daemon/dds_outlet.h"
#include "cairn/daemon/profile.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/topic.h"
#include "nav_msgs/msg/Odometry.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
namespace dds = cairn::idl::dds;

const std::string kLoopbackConfig = CAIRN_SOURCE_DIR "/config/dds/cyclonedds-loopback.xml";
constexpr double kOdomHz = 200.0;

std::set<pid_t> thread_ids() {
  std::set<pid_t> ids;
  for (const auto& e : fs::directory_iterator("/proc/self/task")) ids.insert(std::stoi(e.path().filename().string()));
  return ids;
}

// User + system CPU seconds of these threads of this process.
double cpu_seconds(const std::vector<pid_t>& threads) {
  double ticks = 0.0;
  for (pid_t t : threads) {
    std::ifstream in("/proc/self/task/" + std::to_string(t) + "/stat");
    std::string line;
    std::getline(in, line);
    std::istringstream rest(line.substr(line.rfind(')') + 2));  // after "pid (comm) "
    std::string field;
    for (int k = 3; k <= 15 && rest >> field; ++k) {
      if (k == 14 || k == 15) ticks += std::stod(field);  // utime, stime
    }
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

void sleep_until(Time t) {
  timespec ts{static_cast<time_t>(t.ns() / 1000000000), static_cast<long>(t.ns() % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void publish_at_rate(daemon::DdsOutlet& outlet, Duration duration) {
  daemon::OdometrySample s;
  const Time start = monotonic_now();
  for (std::uint64_t k = 0;; ++k) {
    const Time due = start + Duration::seconds(static_cast<double>(k) / kOdomHz);
    if (due >= start + duration) break;
    sleep_until(due);
    s.stamp = monotonic_now();
    outlet.publish_odometry(s);
  }
}

daemon::RobotProfile profile_with_spin(double spin_us) {
  daemon::RobotProfile profile;
  profile.name = "dds-handover-spin-test";
  profile.dds.enabled = true;
  profile.dds.config_file = kLoopbackConfig;
  profile.dds.map_points_period_s = 0.0;
  profile.dds.status_period_s = 0.0;
  profile.dds.commands = false;
  profile.dds.handover_spin_us = spin_us;
  return profile;
}

// Takes rt/odom on its own participant until destroyed.
class OdometryCounter {
 public:
  OdometryCounter()
      : participant_(dds::ParticipantOptions{0, "file://" + kLoopbackConfig, "/"}),
        topic_(participant_, "rt/odom", nav_msgs_msg_dds__Odometry__desc),
        reader_(topic_, dds::default_profile()),
        thread_([this] {
          while (!stop_.load()) {
            reader_.wait(Duration::milliseconds(20));
            taken_ += reader_.take_each<nav_msgs_msg_dds__Odometry_>([](const auto&) {});
          }
        }) {}
  ~OdometryCounter() {
    stop_ = true;
    thread_.join();
  }
  OdometryCounter(const OdometryCounter&) = delete;
  OdometryCounter& operator=(const OdometryCounter&) = delete;
  std::uint64_t taken() const { return taken_.load(); }

 private:
  dds::Participant participant_;
  dds::Topic topic_;
  dds::Reader reader_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> taken_{0};
  std::thread thread_;
};

TEST(DdsHandoverSpin, FindsMostHandOversWhilePollingAndStopsWhenTheProducerDoes) {
  REQUIRE_LOOPBACK_NAMESPACE();
  OdometryCounter subscriber;
  daemon::DdsOutlet outlet(profile_with_spin(200.0), {});
  const std::set<pid_t> before = thread_ids();
  outlet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<pid_t> outlet_threads;
  for (pid_t id : thread_ids()) {
    if (before.count(id) == 0) outlet_threads.push_back(id);
  }
  ASSERT_FALSE(outlet_threads.empty());
  publish_at_rate(outlet, Duration::seconds(1.0));  // discovery; the predictor warms up

  const daemon::DdsOutletStats s0 = outlet.stats();
  const double cpu0 = cpu_seconds(outlet_threads);
  publish_at_rate(outlet, Duration::seconds(3.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const daemon::DdsOutletStats s1 = outlet.stats();
  const double cpu1 = cpu_seconds(outlet_threads);
  const std::uint64_t published = s1.odometry_published - s0.odometry_published;
  std::printf("published %lu, polled %lu in %lu windows, outlet threads' CPU %.2f s in 3 s\n", published,
              s1.polled_handovers - s0.polled_handovers, s1.polling_windows - s0.polling_windows, cpu1 - cpu0);
  EXPECT_GE(published, 590u);
  // Polled: at most one hand-over per window, and many of them. Idle, ~75 % are; a loaded machine makes
  // the producer's own timing irregular (no prediction then) and deschedules the outlet thread.
  EXPECT_GE(s1.polled_handovers - s0.polled_handovers, published / 4);
  EXPECT_LE(s1.polled_handovers - s0.polled_handovers, s1.polling_windows - s0.polling_windows);
  // Polling 2 x 200 us per 5 ms period is 8 % of a core; always polling would be 100 %.
  EXPECT_LT(cpu1 - cpu0, 0.3 * 3.0) << "the outlet threads used " << (cpu1 - cpu0) << " s of CPU in 3 s";

  // Quiet producer: a few more windows (missed periods), then sleep.
  const daemon::DdsOutletStats s2 = outlet.stats();
  const double cpu2 = cpu_seconds(outlet_threads);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const daemon::DdsOutletStats s3 = outlet.stats();
  EXPECT_LE(s3.polling_windows - s2.polling_windows, 5u);
  EXPECT_LT(cpu_seconds(outlet_threads) - cpu2, 0.05);
  outlet.stop();

  // The subscriber got them (reliable /odom, depth 10, taken every <= 20 ms).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GE(subscriber.taken(), s1.odometry_published * 95 / 100);
}

TEST(DdsHandoverSpin, OffTheOutletThreadNeverPolls) {
  REQUIRE_LOOPBACK_NAMESPACE();
  daemon::DdsOutlet outlet(profile_with_spin(0.0), {});
  outlet.start();
  publish_at_rate(outlet, Duration::seconds(1.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const daemon::DdsOutletStats s = outlet.stats();
  outlet.stop();
  EXPECT_GE(s.odometry_published, 190u);
  EXPECT_EQ(s.polling_windows, 0u);
  EXPECT_EQ(s.polled_handovers, 0u);
}

// /odom is reliable: a burst faster than the outlet thread writes is queued, not replaced by its newest
// state (a LatestValueMailbox would keep only a few of these).
TEST(DdsOutletOdometryQueue, ABurstIsPublishedWhole) {
  REQUIRE_LOOPBACK_NAMESPACE();
  OdometryCounter subscriber;
  daemon::DdsOutlet outlet(profile_with_spin(0.0), {});
  outlet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // discovery
  daemon::OdometrySample s;
  for (int k = 0; k < 200; ++k) {
    s.stamp = monotonic_now();
    outlet.publish_odometry(s);
  }
  for (int waited = 0; waited < 100 && outlet.stats().odometry_published < 200; ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const daemon::DdsOutletStats st = outlet.stats();
  outlet.stop();
  EXPECT_EQ(st.odometry_published, 200u);
  EXPECT_EQ(st.odometry_dropped, 0u);
  // Offered while the outlet thread is not running: the ring (>= 256; the SPSC ring rounds its size up to
  // 2^k - 1) fills, and the overflow is counted, not blocked on.
  daemon::DdsOutlet stopped(profile_with_spin(0.0), {});
  for (int k = 0; k < 2000; ++k) stopped.publish_odometry(s);
  EXPECT_GE(stopped.stats().odometry_dropped, 2000u - 1023u);
  EXPECT_LE(stopped.stats().odometry_dropped, 2000u - 256u);
}

}  // namespace
}  // namespace cairn::testing
