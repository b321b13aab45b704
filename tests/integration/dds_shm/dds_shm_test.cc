// iceoryx shared memory for cairnd's participant (dds.shared_memory; shared_memory_supervisor.h).
//  - With no RouDi running, cairnd starts iox-roudi, says "shared memory on" at start-up, and a
//    subscriber process with shared memory enabled (this binary, --subscriber) receives /points through
//    iceoryx: its reader is on shared memory and lo carries far fewer bytes than it received. After
//    cairnd exits, the RouDi it started exits too (and takes its /dev/shm files with it).
//  - With roudi_command a program that never gets ready (sleep 100) or that does not exist, start-up
//    falls back within the timeout (+ margin), warns with the reason, and /points still arrives over UDP.
// The subscriber is a separate process because a RouDi SIGTERMs every process still registered with it
// when it stops. ctest runs this inside tests/netns-run (only lo); the test skips elsewhere, and also when
// a RouDi not started by this test already runs on the host (it is never touched).

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <dds/ddsc/dds_loan_api.h>
#include <gtest/gtest.h>

#include "../../support/loopback_namespace.h"
#include "cairn/daemon/shared_memory_supervisor.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/topic.h"
#include "process_runner.h"
#include "sensor_msgs/msg/PointCloud2.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
namespace dds = cairn::idl::dds;
using namespace std::chrono_literals;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools/cli/cairn";
const fs::path kLidarProfile = fs::path(CAIRN_SOURCE_DIR) / "tests/integration/daemon/profiles/lidar-only.yaml";
const std::string kLoopbackUri = "file://" CAIRN_SOURCE_DIR "/config/dds/cyclonedds-loopback.xml";
const std::string kSharedMemoryPart =
    "<CycloneDDS><Domain Id=\"any\"><SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel>"
    "</SharedMemory></Domain></CycloneDDS>";

// ---- the subscriber process -----------------------------------------------------------------------

// Takes rt/points for `seconds`, then prints "<samples> <payload bytes> <reader on shared memory 0|1>".
int run_subscriber(bool shared_memory, double seconds) {
  const std::string config = shared_memory ? kLoopbackUri + "," + kSharedMemoryPart : kLoopbackUri;
  dds::Participant participant(dds::ParticipantOptions{0, config, "/"});
  dds::Topic points(participant, "rt/points", sensor_msgs_msg_dds__PointCloud2__desc);
  dds::Reader reader(points, dds::sensor_data_profile());
  std::uint64_t samples = 0, bytes = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    reader.wait(Duration::milliseconds(50));
    samples += reader.take_each<sensor_msgs_msg_dds__PointCloud2_>([&](const auto& m) { bytes += m.data._length; });
  }
  std::printf("%lu %lu %d\n", samples, bytes, dds_is_shared_memory_available(reader.handle()) ? 1 : 0);
  return 0;
}

struct Received {
  std::uint64_t samples = 0, bytes = 0;
  bool on_shared_memory = false;
  std::uint64_t lo_bytes = 0;  // sent on lo meanwhile (the namespace's only interface)
};

std::uint64_t lo_transmitted_bytes() {
  std::ifstream dev("/proc/net/dev");  // this network namespace's counters
  std::string line;
  while (std::getline(dev, line)) {
    std::istringstream fields(line);
    std::string name;
    fields >> name;
    if (name != "lo:") continue;
    std::uint64_t v[9] = {};
    for (auto& x : v) fields >> x;
    return v[8];  // receive: bytes packets errs drop fifo frame compressed multicast; then transmit bytes
  }
  return 0;
}

Received receive_points(const fs::path& dir, bool shared_memory, double seconds) {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const std::uint64_t lo_before = lo_transmitted_bytes();
  const fs::path log = dir / (shared_memory ? "subscriber-shm" : "subscriber-udp");
  EXPECT_EQ(run_to_completion({self, "--subscriber", shared_memory ? "shm" : "udp", std::to_string(seconds)}, log, 30s),
            0)
      << read_file(log.string() + ".err");
  Received r;
  r.lo_bytes = lo_transmitted_bytes() - lo_before;
  int shm = 0;
  std::istringstream(read_file(log.string() + ".out")) >> r.samples >> r.bytes >> shm;
  r.on_shared_memory = shm == 1;
  return r;
}

// ---- helpers ----------------------------------------------------------------------------------------

fs::path make_recording(const fs::path& dir, int seconds) {
  const fs::path recording = dir / "room.mcap";
  EXPECT_EQ(run_to_completion({kCairn.string(), "simulate", "vlp16-room", "--profile", kLidarProfile.string(), "-o",
                               recording.string(), "--duration-s", std::to_string(seconds)},
                              dir / "simulate"),
            0);
  return recording;
}

fs::path write_profile(const fs::path& dir, const std::string& name, const std::string& dds_keys) {
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << read_file(kLidarProfile) << "dds:\n  enabled: true\n  config_file: "
                   << kLoopbackUri.substr(7) << "\n  map_points_period_s: 0\n" << dds_keys;
  return p;
}

// Waits until cairnd's stderr holds `text`; false after `timeout` or when cairnd exited.
bool wait_for_log(ChildProcess& cairnd, const std::string& text, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (cairnd.stderr_text().find(text) != std::string::npos) return true;
    if (!cairnd.running()) return cairnd.stderr_text().find(text) != std::string::npos;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

pid_t parent_of(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(text.substr(close + 2));
  char state = 0;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return ppid;
}

// Gone or a zombie waiting for its new parent to reap it.
bool process_gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;
  const std::size_t close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] == 'Z';
}

#define REQUIRE_NO_FOREIGN_ROUDI()                                                                   \
  if (const auto foreign = daemon::running_roudi_pid())                                              \
  GTEST_SKIP() << "a RouDi (pid " << *foreign << ") not started by this test runs on this host; it is " \
                  "left alone"

TEST(DdsSharedMemory, CairndStartsRoudiPublishesThroughIceoryxAndStopsIt) {
  REQUIRE_LOOPBACK_NAMESPACE();
  REQUIRE_NO_FOREIGN_ROUDI();
  const char* path_env = std::getenv("PATH");
  if (!daemon::find_program("iox-roudi", path_env ? path_env : "")) {
    GTEST_SKIP() << "iox-roudi not installed (Debian package iceoryx; tools/setup-deps installs it)";
  }
  const fs::path dir = fresh_temp_dir("dds-shm-roudi");
  const fs::path recording = make_recording(dir, 10);
  ChildProcess cairnd({kCairnd.string(), "--config", write_profile(dir, "shm", "  shared_memory: true\n").string(),
                       "--replay", recording.string(), "--output-dir", (dir / "out").string()},
                      {}, dir / "cairnd");
  ASSERT_TRUE(wait_for_log(cairnd, "shared memory on, iceoryx via iox-roudi started by cairnd", 15s))
      << cairnd.stderr_text();
  const std::optional<pid_t> roudi = daemon::running_roudi_pid();
  ASSERT_TRUE(roudi.has_value()) << "no RouDi holds the lock";
  EXPECT_EQ(parent_of(*roudi), cairnd.pid()) << "the RouDi is cairnd's child";

  const Received r = receive_points(dir, true, 3.0);
  std::printf("shared memory: %lu samples, %lu payload bytes received, lo carried %lu bytes\n", r.samples, r.bytes,
              r.lo_bytes);
  EXPECT_GE(r.samples, 10u) << "10 Hz sweeps for 3 s";
  EXPECT_TRUE(r.on_shared_memory) << "the subscriber's reader is not on iceoryx";
  // Each sweep is ~0.7 MB; over UDP lo would carry at least that. Through iceoryx only discovery and
  // the other topics' traffic remain.
  EXPECT_LT(r.lo_bytes, r.bytes / 5) << r.samples << " samples of " << r.bytes << " bytes, lo carried " << r.lo_bytes;

  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = process_gone(*roudi);
    if (!gone) std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(gone) << "RouDi pid " << *roudi << " still runs after cairnd exited";
  EXPECT_EQ(daemon::running_roudi_pid(), std::nullopt);
  EXPECT_FALSE(fs::exists("/dev/shm/iceoryx_mgmt")) << "RouDi's shared memory left behind";
}

TEST(DdsSharedMemory, RoudiThatNeverGetsReadyOrIsMissingFallsBackToUdpInTime) {
  REQUIRE_LOOPBACK_NAMESPACE();
  REQUIRE_NO_FOREIGN_ROUDI();
  const fs::path dir = fresh_temp_dir("dds-shm-fallback");
  const fs::path recording = make_recording(dir, 8);

  // A program that never becomes a RouDi: start-up waits the 1 s timeout, then goes on without it.
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess cairnd({kCairnd.string(), "--config",
                       write_profile(dir, "never-ready",
                                     "  shared_memory: true\n  roudi_command: sleep 100\n  roudi_start_timeout_s: 1\n")
                           .string(),
                       "--replay", recording.string(), "--output-dir", (dir / "out").string()},
                      {}, dir / "cairnd");
  ASSERT_TRUE(wait_for_log(cairnd, "dds.shared_memory off: fallback to UDP", 10s)) << cairnd.stderr_text();
  const double start_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(start_s, 1.0);
  EXPECT_LT(start_s, 1.0 + 2.5) << "timeout + stop grace (1 s) + start-up";
  EXPECT_NE(cairnd.stderr_text().find("iceoryx shared memory is off, publishing over UDP only: sleep (pid"),
            std::string::npos)
      << cairnd.stderr_text();
  EXPECT_NE(cairnd.stderr_text().find("not ready within 1 s"), std::string::npos) << cairnd.stderr_text();

  const Received r = receive_points(dir, false, 2.0);
  std::printf("fallback after %.2f s; UDP: %lu samples, %lu payload bytes received, lo carried %lu bytes\n", start_s,
              r.samples, r.bytes, r.lo_bytes);
  EXPECT_GE(r.samples, 5u) << "10 Hz sweeps for 2 s, over UDP";
  EXPECT_FALSE(r.on_shared_memory);
  EXPECT_GT(r.lo_bytes, r.bytes) << "over UDP, lo carries every sample";
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();

  // A program that does not exist: no wait at all.
  const auto t1 = std::chrono::steady_clock::now();
  ChildProcess missing({kCairnd.string(), "--config",
                        write_profile(dir, "missing", "  shared_memory: true\n  roudi_command: cairn-test-no-roudi\n")
                            .string(),
                        "--replay", recording.string(), "--output-dir", (dir / "out-missing").string()},
                       {}, dir / "cairnd-missing");
  ASSERT_TRUE(wait_for_log(missing, "dds.shared_memory off: fallback to UDP", 10s)) << missing.stderr_text();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(), 2.0);
  EXPECT_NE(missing.stderr_text().find("cairn-test-no-roudi not found on PATH"), std::string::npos)
      << missing.stderr_text();
  ASSERT_TRUE(wait_for_log(missing, "running profile", 10s)) << missing.stderr_text();  // signals handled now
  missing.send_signal(SIGTERM);
  EXPECT_EQ(missing.wait_for(20s), 0) << missing.stderr_text();
  EXPECT_EQ(daemon::running_roudi_pid(), std::nullopt);
}

}  // namespace
}  // namespace cairn::testing

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--subscriber") {
    return cairn::testing::run_subscriber(std::string(argv[2]) == "shm", std::stod(argv[3]));
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
