// LiveEmitter (cairn-sim --live): datagrams reach a loopback receiver at their due time, the Xsens pty
// behind the profile's device_path is configured by cairnd's own XsensConfigurator (as at cairnd
// start-up) and rejects an unsupported rate, stop ends the wait, the symlinks are managed safely, and
// CAN frames of a can.candump_stream source go out as `candump -L` lines on a pty.

#include <fcntl.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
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
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/candump_log.h"
#include "cairn/drivers/transport/byte_stream_reader.h"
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

  // tracks_candump: the tracks read a candump stream at dir/dev/tracks instead of SocketCAN vcan0.
  explicit Fixture(const std::string& name, bool tracks_candump = false)
      : dir(fs::temp_directory_path() / ("cairn-live-emitter-" + name)) {
    const std::string can =
        tracks_candump ? "{candump_stream: " + (dir / "dev/tracks").string() + "}" : std::string("{interface: vcan0}");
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
                                     "    can: "
                                  << can << "\n    expected_rate_hz: 200\n";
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

TEST(LiveEmitter, CandumpStreamSourceGetsEachCanFrameAsOneWallClockStampedLine) {
  Fixture f("candump", true);
  std::atomic<bool> stop{false};
  LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
  drivers::ByteStreamReader reader(drivers::ByteStreamReaderOptions{(f.dir / "dev/tracks").string()});
  emitter.start();
  drivers::CanFrame tpdo;
  tpdo.id = 0x181;
  tpdo.len = 8;
  tpdo.data = {0xE8, 0x03, 0, 0, 0xF4, 0x01, 0, 0};
  std::array<std::byte, 16> wire{};
  const auto size = drivers::encode_wire_frame(tpdo, wire);
  ASSERT_TRUE(size.ok() && *size == 16U);
  const Time wall_before = realtime_now();
  ASSERT_TRUE(emitter.emit(kSimStart + Duration::milliseconds(10), f.stream("/tracks/data"), wire));
  ASSERT_TRUE(emitter.emit(kSimStart + Duration::milliseconds(20), f.stream("/tracks/data"), wire));
  EXPECT_EQ(emitter.stats().sent, 2U);
  EXPECT_EQ(emitter.stats().not_emitted, 0U);

  std::string text;
  std::array<std::byte, 256> buffer{};
  for (int i = 0; i < 20 && std::count(text.begin(), text.end(), '\n') < 2; ++i) {
    const drivers::ReceiveResult r = reader.read(buffer, Duration::milliseconds(50));
    if (r.ok()) text.append(reinterpret_cast<const char*>(buffer.data()), r.bytes);
  }
  const std::string first = text.substr(0, text.find('\n'));
  EXPECT_TRUE(first.ends_with(" can0 181#E8030000F4010000")) << text;
  const auto parsed = drivers::parse_candump_line(first, 1);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->record.frame, tpdo);
  EXPECT_NEAR((parsed->record.timestamp - wall_before).to_seconds(), 0.0, 1.0) << "not the wall clock: " << first;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
}

// The other direction: `candump -L` lines cairnd writes into the tracks pty (its drive commands)
// reach the CAN frame handler while the emitter waits, stamped with their simulated arrival time; a
// line that is no frame is counted, not handed on.
TEST(LiveEmitter, LinesWrittenIntoTheTracksPtyReachTheFrameHandler) {
  Fixture f("candump-in", true);
  std::atomic<bool> stop{false};
  LiveEmitter emitter(f.profile, *f.streams, kSimStart, stop);
  std::vector<std::pair<Time, drivers::CanFrame>> got;
  emitter.set_can_frame_handler([&](Time t, const drivers::CanFrame& frame) { got.emplace_back(t, frame); });
  const int writer = ::open((f.dir / "dev/tracks").c_str(), O_WRONLY | O_NOCTTY);
  ASSERT_GE(writer, 0);
  emitter.start();
  const std::string lines = "(1766612345.000000) can0 201#E8030000\nnot a frame\n(1766612345.000100) can0 202#18FCFFFF\n";
  ASSERT_EQ(::write(writer, lines.data(), lines.size()), static_cast<ssize_t>(lines.size()));
  std::array<std::byte, 16> wire{};
  drivers::CanFrame sync;
  sync.id = 0x080;
  ASSERT_TRUE(drivers::encode_wire_frame(sync, wire).ok());
  ASSERT_TRUE(emitter.emit(kSimStart + Duration::milliseconds(100), f.stream("/tracks/data"), wire));
  ::close(writer);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].second.id, 0x201U);
  EXPECT_EQ(got[0].second.len, 4);
  EXPECT_EQ(got[0].second.data[0], 0xE8);
  EXPECT_EQ(got[1].second.id, 0x202U);
  EXPECT_GE(got[0].first, kSimStart);
  EXPECT_LE(got[1].first, kSimStart + Duration::milliseconds(150)) << "stamped in simulated time";
  EXPECT_EQ(emitter.stats().can_frames_received, 2U);
  EXPECT_EQ(emitter.stats().can_lines_rejected, 1U);
}

}  // namespace
}  // namespace cairn::sim
