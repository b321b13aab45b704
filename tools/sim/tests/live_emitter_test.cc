// LiveEmitter (cairn-sim --live): datagrams reach a loopback receiver at their due time, the Xsens pty
// behind the profile's device_path is configured by cairnd's own XsensConfigurator (as at cairnd
// start-up) and rejects an unsupported rate, stop ends the wait, and the symlinks are managed safely.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/daemon/device_source.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/transport/serial_port.h"
#include "cairn/drivers/xsens/xsens_configurator.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"
#include "cairn/sim/live_emitter.h"

namespace cairn::sim {
namespace {

namespace fs = std::filesystem;

struct LoopbackReceiver {
  int fd = -1;
  std::uint16_t port = 0;
  LoopbackReceiver() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof(a);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
    port = ntohs(a.sin_port);
  }
  ~LoopbackReceiver() { ::close(fd); }
  std::vector<std::byte> receive(int timeout_ms) const {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) return {};
    std::vector<std::byte> out(2048);
    const ssize_t n = ::recv(fd, out.data(), out.size(), 0);
    out.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return out;
  }
};

struct Fixture {
  fs::path dir;
  LoopbackReceiver lidar;
  daemon::RobotProfile profile;
  std::unique_ptr<daemon::RawStreamTable> streams;

  explicit Fixture(const std::string& name) : dir(fs::temp_directory_path() / ("cairn-live-emitter-" + name)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "p.yaml") << "description: live emitter test\n"
                                     "sources:\n"
                                     "  - name: lidar\n"
                                     "    device: velodyne_vlp16\n"
                                     "    udp: {bind_address: 127.0.0.1, streams: [{name: data, port: "
                                  << lidar.port
                                  << "}]}\n    expected_rate_hz: 754\n"
                                     "  - name: imu\n"
                                     "    device: xsens_mti\n"
                                     "    serial: {device_path: "
                                  << (dir / "dev/imu").string()
                                  << ", baud_rate: 921600}\n    expected_rate_hz: 100\n"
                                     "  - name: tracks\n"
                                     "    device: canopen_track_encoders\n"
                                     "    can: {interface: vcan0}\n    expected_rate_hz: 200\n";
    profile = daemon::load_robot_profile(dir / "p.yaml");
    streams = std::make_unique<daemon::RawStreamTable>(profile);
  }
  ~Fixture() { fs::remove_all(dir); }
  std::uint16_t stream(const std::string& topic) const { return *streams->find_by_topic(topic); }
};

const Time kSimStart = Time::from_seconds(1000.0);

TEST(LiveEmitter, SendsEachUdpMessageToLoopbackAtItsDueTime) {
  Fixture f("udp");
  std::atomic<bool> stop{false};
  LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
  emitter.start();
  const std::vector<std::byte> payload{std::byte{1}, std::byte{2}, std::byte{3}};
  ASSERT_TRUE(emitter.emit(kSimStart + Duration::milliseconds(50), f.stream("/lidar/data"), payload));
  const Duration waited = monotonic_now() - emitter.host_start();
  EXPECT_GE(waited.to_seconds(), 0.050);
  EXPECT_LT(waited.to_seconds(), 0.5);
  EXPECT_EQ(f.lidar.receive(1000), payload);
  // CAN has no live transport: counted, not sent.
  ASSERT_TRUE(emitter.emit(kSimStart + Duration::milliseconds(51), f.stream("/tracks/data"), payload));
  EXPECT_EQ(emitter.stats().sent, 1U);
  EXPECT_EQ(emitter.stats().not_emitted, 1U);
}

TEST(LiveEmitter, StopEndsTheWaitWithoutSending) {
  Fixture f("stop");
  std::atomic<bool> stop{false};
  LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
  emitter.start();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stop.store(true);
  });
  const std::vector<std::byte> payload{std::byte{9}};
  EXPECT_FALSE(emitter.emit(kSimStart + Duration::seconds(30.0), f.stream("/lidar/data"), payload));
  stopper.join();
  EXPECT_LT((monotonic_now() - emitter.host_start()).to_seconds(), 5.0);
  EXPECT_TRUE(f.lidar.receive(0).empty());
}

// What cairnd's configurator ended with (plain fields: the configurator runs on its own thread).
struct ConfigurationOutcome {
  bool ok = false;
  std::string error;
  std::vector<drivers::XsensOutputEntry> applied;
  LiveStats stats;
};

// Runs cairnd's configurator against the pty while the emitter keeps emitting MTData2 frames at 100 Hz.
ConfigurationOutcome configure_through_pty(Fixture& f, std::uint16_t imu_rate_hz) {
  std::atomic<bool> stop{false};
  LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
  drivers::SerialPortOptions o;
  o.device_path = (f.dir / "dev/imu").string();
  o.baud_rate = 921600;
  drivers::SerialPort port(o);
  emitter.start();
  ConfigurationOutcome outcome;
  std::atomic<bool> done{false};
  std::thread cairnd_side([&] {
    drivers::SerialPortByteStream link(port);
    drivers::XsensConfiguratorOptions c;
    c.ack_timeout = Duration::milliseconds(200);
    drivers::XsensConfigurator configurator(link, c);
    const auto outputs = daemon::xsens_imu_output_configuration(imu_rate_hz);
    const auto report = configurator.configure(outputs);
    outcome.ok = report.ok();
    if (report.ok()) outcome.applied = report->applied;
    else outcome.error = report.error().message;
    done.store(true);
  });
  const std::vector<std::byte> mtdata2 = drivers::make_xbus_frame(drivers::xbus_mid::kMtData2);
  for (int k = 1; !done.load() && k < 300; ++k) {
    emitter.emit(kSimStart + Duration::milliseconds(10) * k, f.stream("/imu/data"), mtdata2);
  }
  cairnd_side.join();
  outcome.stats = emitter.stats();
  return outcome;
}

TEST(LiveEmitter, XsensPtyAnswersTheStartUpConfigurationLikeAnMti100) {
  Fixture f("xsens");
  const ConfigurationOutcome run = configure_through_pty(f, 400);
  ASSERT_TRUE(run.ok) << run.error;
  EXPECT_EQ(run.applied, daemon::xsens_imu_output_configuration(400));
  EXPECT_EQ(run.stats.xsens_commands, 3U);
  EXPECT_EQ(run.stats.dropped, 0U);
}

TEST(LiveEmitter, XsensPtyRejectsARateThatDoesNotDivideTheInternalRate) {
  Fixture f("xsens-bad-rate");
  const ConfigurationOutcome run = configure_through_pty(f, 300);
  ASSERT_FALSE(run.ok);
  EXPECT_NE(run.error.find("error 33"), std::string::npos) << run.error;
}

TEST(LiveEmitter, ReplacesAStaleSymlinkRemovesItAtTheEndAndNeverReplacesAFile) {
  Fixture f("links");
  const fs::path link = f.dir / "dev/imu";
  fs::create_directories(link.parent_path());
  fs::create_symlink("/nonexistent/stale-pty", link);
  std::atomic<bool> stop{false};
  {
    LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
    ASSERT_TRUE(fs::is_symlink(link));
    EXPECT_TRUE(fs::read_symlink(link).string().starts_with("/dev/pts/")) << fs::read_symlink(link);
  }
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
  std::ofstream(link) << "a real file";
  EXPECT_THROW(LiveEmitter(f.profile, *f.streams, kSimStart, stop), std::runtime_error);
  EXPECT_TRUE(fs::is_regular_file(link));
}

}  // namespace
}  // namespace cairn::sim
