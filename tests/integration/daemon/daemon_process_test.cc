// End-to-end tests of the cairnd and cairn executables. Live cases bind the lidar ports on every
// address, so ctest runs this binary inside tests/netns-run (a network namespace with only lo).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cairn/core/mcap_reader.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"
#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools/cli/cairn";
const fs::path kProfile = fs::path(CAIRN_SOURCE_DIR) / "tests/integration/daemon/profiles/lidar-only.yaml";

struct GeneratedPacket {
  std::uint16_t port;
  std::vector<std::byte> payload;
};

std::vector<GeneratedPacket> generate_packets(double seconds) {
  std::vector<GeneratedPacket> packets;
  drivers::Vlp16RoomGeneratorOptions options;
  options.duration_s = seconds;
  drivers::Vlp16RoomGenerator::generate(options, [&](Time, std::uint16_t port, std::span<const std::byte> p) {
    packets.push_back({port, std::vector<std::byte>(p.begin(), p.end())});
  });
  return packets;
}

std::uint32_t packet_stamp(std::span<const std::byte> p) {
  std::uint32_t v = 0;
  std::memcpy(&v, p.data() + 1200, 4);
  return v;
}

// Sends generated data packets to 127.0.0.1 at the VLP-16 rate; records when each went out.
class UdpFeeder {
 public:
  explicit UdpFeeder(std::vector<GeneratedPacket> packets) : packets_(std::move(packets)) {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  }
  ~UdpFeeder() {
    stop();
    close(fd_);
  }
  void start() {
    thread_ = std::thread([this] {
      const auto start = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < packets_.size() && !stop_; ++i) {
        const auto due = start + std::chrono::microseconds(static_cast<std::int64_t>(i * 1327.104));
        std::this_thread::sleep_until(due);
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_port = htons(packets_[i].port);
        to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        sendto(fd_, packets_[i].payload.data(), packets_[i].payload.size(), 0, reinterpret_cast<sockaddr*>(&to),
               sizeof(to));
        std::lock_guard lock(mutex_);
        sent_at_.push_back(std::chrono::steady_clock::now());
      }
    });
  }
  void stop() {
    stop_ = true;
    wait();
  }
  void wait() {
    if (thread_.joinable()) thread_.join();
  }
  std::size_t sent() {
    std::lock_guard lock(mutex_);
    return sent_at_.size();
  }
  std::vector<std::chrono::steady_clock::time_point> sent_at() {
    std::lock_guard lock(mutex_);
    return sent_at_;
  }
  const std::vector<GeneratedPacket>& packets() const { return packets_; }

 private:
  std::vector<GeneratedPacket> packets_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::chrono::steady_clock::time_point> sent_at_;
};

// Collects sd_notify datagrams sent to a socket the test owns, as systemd would.
class NotifyListener {
 public:
  explicit NotifyListener(const fs::path& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    fs::remove(path);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    timeval tv{0, 50000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    thread_ = std::thread([this] {
      char buffer[4096];
      while (!stop_) {
        const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
        if (n <= 0) continue;
        std::lock_guard lock(mutex_);
        messages_.push_back({std::chrono::steady_clock::now(), std::string(buffer, static_cast<std::size_t>(n))});
      }
    });
  }
  ~NotifyListener() {
    stop_ = true;
    thread_.join();
    close(fd_);
  }
  struct Message {
    std::chrono::steady_clock::time_point at;
    std::string text;
  };
  std::vector<Message> messages() {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  std::size_t count(const std::string& text) {
    std::size_t n = 0;
    for (const Message& m : messages()) n += m.text == text ? 1 : 0;
    return n;
  }

 private:
  fs::path path_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<Message> messages_;
};

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_file(path)); }

fs::path simulate(const fs::path& dir, double seconds) {
  const fs::path out = dir / "room.mcap";
  EXPECT_EQ(run_to_completion({kCairn.string(), "simulate", "vlp16-room", "--profile", kProfile.string(), "-o",
                               out.string(), "--duration-s", std::to_string(seconds)},
                              dir / "simulate"),
            0);
  return out;
}

TEST(CairndReplay, WritesMapAndSummaryOfWhatItDecoded) {
  const fs::path dir = fresh_temp_dir("replay");
  const fs::path recording = simulate(dir, 3.0);
  ChildProcess cairnd({kCairnd.string(), "--config", kProfile.string(), "--replay", recording.string(), "--max-speed",
                       "--output-dir", (dir / "out").string()},
                      {}, dir / "cairnd");
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();
  const nlohmann::json s = read_json(dir / "out/summary.json");
  const auto& lidar = s["lidar"]["decode.vlp16"];
  EXPECT_GE(lidar["packets"].get<int>(), 2250);  // 3 s x 753.5 packets/s
  EXPECT_EQ(lidar["decode_errors"].get<int>(), 0);
  EXPECT_GE(lidar["sweeps"].get<int>(), 28);    // 10 Hz
  EXPECT_EQ(lidar["product_id_byte"].get<int>(), 0x22);
  EXPECT_GT(s["map"]["voxels"].get<int>(), 5000);
  EXPECT_TRUE(fs::file_size(dir / "out/map.ply") > 1000);
  EXPECT_NE(cairnd.stdout_text().find("decoded"), std::string::npos) << cairnd.stdout_text();
}

TEST(CairndReplay, LockstepReplaysProduceByteIdenticalArtifacts) {
  const fs::path dir = fresh_temp_dir("lockstep");
  const fs::path recording = simulate(dir, 2.0);
  for (const char* run : {"a", "b"}) {
    ASSERT_EQ(run_to_completion({kCairn.string(), "replay", "--config", kProfile.string(), "--replay",
                                 recording.string(), "--lockstep", "--record", "rerecorded.mcap", "--output-dir",
                                 (dir / run).string()},
                                dir / run),
              0);
  }
  for (const char* artifact : {"map.ply", "summary.json", "rerecorded.mcap"}) {
    const std::string a = read_file(dir / "a" / artifact);
    const std::string b = read_file(dir / "b" / artifact);
    EXPECT_GT(a.size(), 100u) << artifact;
    EXPECT_TRUE(a == b) << artifact << " differs between two lockstep replays";
  }
  // The re-recording holds every replayed packet.
  const McapReader original(recording);
  const McapReader rerecorded(dir / "a/rerecorded.mcap");
  ASSERT_TRUE(original.statistics() && rerecorded.statistics());
  EXPECT_EQ(original.statistics()->message_count, rerecorded.statistics()->message_count);
}

TEST(CairndReplay, RatePacesReplayByRecordedTime) {
  const fs::path dir = fresh_temp_dir("rate");
  const fs::path recording = simulate(dir, 2.0);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", kProfile.string(), "--replay", recording.string(),
                               "--rate", "2", "--no-map", "--output-dir", (dir / "out").string()},
                              dir / "cairnd"),
            0);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(wall_s, 0.95);  // 2 s of recording at twice real time
  EXPECT_LT(wall_s, 3.0);
}

TEST(CairndStartup, BadConfigExitsOneAndNamesFileLineAndColumn) {
  const fs::path dir = fresh_temp_dir("badconfig");
  const fs::path bad = dir / "bad.yaml";
  {
    std::ofstream out(bad);
    out << "description: test\nsources:\n  - name: vlp16\n    device: velodyne_vlp16\n    udp:\n      streams: [{name: "
           "data, port: 2368}]\n    rate_hz: 10\n";
  }
  ChildProcess cairnd({kCairnd.string(), "--config", bad.string(), "--output-dir", dir.string()}, {}, dir / "cairnd");
  ASSERT_EQ(cairnd.wait_for(20s), 1);
  EXPECT_NE(cairnd.stderr_text().find("bad.yaml:7:5"), std::string::npos) << cairnd.stderr_text();
}

class CairndLive : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  fs::path dir_;
};

TEST_F(CairndLive, SigtermDrainsFlushesRecordingAndExitsZeroWithinTwoSeconds) {
  for (const int signal : {SIGTERM, SIGINT}) {
    const fs::path out = dir_ / std::to_string(signal);
    ChildProcess cairnd({kCairnd.string(), "--config", kProfile.string(), "--record", "live.mcap", "--output-dir",
                         out.string()},
                        {}, out.string() + "-cairnd");
    std::this_thread::sleep_for(500ms);  // sockets open
    UdpFeeder feeder(generate_packets(1.5));
    feeder.start();
    feeder.wait();  // all sent
    ASSERT_GT(feeder.sent(), 1000u);
    std::this_thread::sleep_for(100ms);
    const auto t0 = std::chrono::steady_clock::now();
    cairnd.send_signal(signal);
    const auto status = cairnd.wait_for(5s);
    const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(status.has_value()) << "cairnd did not exit after signal " << signal;
    EXPECT_EQ(*status, 0) << cairnd.stderr_text();
    EXPECT_LT(stop_s, 2.0);
    const McapReader reader(out / "live.mcap");
    ASSERT_TRUE(reader.has_summary()) << "recording was not closed properly";
    EXPECT_EQ(reader.statistics()->message_count, feeder.sent());
    const nlohmann::json s = read_json(out / "summary.json");
    EXPECT_EQ(s["sources"]["vlp16"]["packets"].get<std::size_t>(), feeder.sent());
    EXPECT_GT(s["lidar"]["decode.vlp16"]["sweeps"].get<int>(), 5);
  }
}

TEST_F(CairndLive, SigkillLosesAtMostTheLastSecondOfTheRecording) {
  ChildProcess cairnd({kCairnd.string(), "--config", kProfile.string(), "--record", "killed.mcap", "--output-dir",
                       dir_.string()},
                      {}, dir_ / "cairnd");
  std::this_thread::sleep_for(500ms);
  UdpFeeder feeder(generate_packets(6.0));
  feeder.start();
  std::this_thread::sleep_for(3s);
  const auto kill_time = std::chrono::steady_clock::now();
  cairnd.send_signal(SIGKILL);
  ASSERT_TRUE(cairnd.wait_for(5s).has_value());
  feeder.stop();

  std::set<std::uint32_t> recorded;
  const McapReader reader(dir_ / "killed.mcap");
  EXPECT_FALSE(reader.has_summary());
  const McapReadResult r = reader.read_messages([&](const McapMessageView& m) {
    if (m.data.size() == 1206) recorded.insert(packet_stamp(m.data));
    return true;
  });
  EXPECT_FALSE(r.crc_mismatch);
  const auto sent_at = feeder.sent_at();
  std::size_t older = 0;
  std::size_t missing_older = 0;
  for (std::size_t i = 0; i < sent_at.size(); ++i) {
    const GeneratedPacket& p = feeder.packets()[i];
    if (p.payload.size() != 1206 || sent_at[i] >= kill_time - 1s) continue;
    ++older;
    missing_older += recorded.count(packet_stamp(p.payload)) ? 0 : 1;
  }
  EXPECT_GT(older, 1000u);
  EXPECT_EQ(missing_older, 0u) << "packets older than 1 s before SIGKILL were lost";
}

TEST_F(CairndLive, NotifiesReadyStatusWatchdogAndStopping) {
  const fs::path socket_path = dir_ / "notify.sock";
  NotifyListener listener(socket_path);
  ChildProcess cairnd({kCairnd.string(), "--config", kProfile.string(), "--no-map", "--output-dir", dir_.string()},
                      {{"NOTIFY_SOCKET", socket_path.string()}, {"WATCHDOG_USEC", "400000"}}, dir_ / "cairnd");
  std::this_thread::sleep_for(1500ms);
  cairnd.send_signal(SIGTERM);
  ASSERT_EQ(cairnd.wait_for(5s), 0) << cairnd.stderr_text();
  std::this_thread::sleep_for(100ms);
  const auto messages = listener.messages();
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front().text, "READY=1");
  EXPECT_GE(listener.count("WATCHDOG=1"), 5u);  // every 0.2 s for 1.5 s
  EXPECT_EQ(messages.back().text, "STOPPING=1");
  bool status_seen = false;
  for (const auto& m : messages) status_seen = status_seen || m.text.rfind("STATUS=ok |", 0) == 0;
  EXPECT_TRUE(status_seen);
}

TEST_F(CairndLive, StalledStageStopsTheWatchdogPet) {
  const fs::path socket_path = dir_ / "notify.sock";
  NotifyListener listener(socket_path);
  ChildProcess cairnd({kCairnd.string(), "--config", kProfile.string(), "--no-map", "--output-dir", dir_.string(),
                       "--inject-stall", "decode.vlp16:0.6"},
                      {{"NOTIFY_SOCKET", socket_path.string()}, {"WATCHDOG_USEC", "400000"}}, dir_ / "cairnd");
  const auto started = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(2500ms);
  cairnd.send_signal(SIGTERM);
  ASSERT_EQ(cairnd.wait_for(5s), 0) << cairnd.stderr_text();
  std::size_t pets_before = 0;
  std::size_t pets_after = 0;
  bool stalled_status = false;
  for (const auto& m : listener.messages()) {
    const double t = std::chrono::duration<double>(m.at - started).count();
    if (m.text == "WATCHDOG=1") (t < 0.5 ? pets_before : pets_after) += t < 0.5 || t > 1.2 ? 1 : 0;
    stalled_status = stalled_status || m.text.find("STALLED (decode.vlp16)") != std::string::npos;
  }
  EXPECT_GE(pets_before, 1u);
  EXPECT_EQ(pets_after, 0u) << "watchdog was still petted while a stage was stalled";
  EXPECT_TRUE(stalled_status);
}

TEST(CairnImport, PcapCaptureBecomesARecordingThatReplays) {
  const fs::path pcap = fs::path(CAIRN_SHARED_DATA_DIR) / "lidar-pcaps-rust-lidar-utils/velodyne_example.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "shared data not available: " << pcap;
  const fs::path dir = fresh_temp_dir("import");
  const fs::path out = dir / "capture.mcap";
  ASSERT_EQ(run_to_completion({kCairn.string(), "import", "pcap", pcap.string(), "--profile", kProfile.string(), "-o",
                               out.string()},
                              dir / "import"),
            0);
  const McapReader reader(out);
  ASSERT_TRUE(reader.statistics());
  EXPECT_EQ(reader.statistics()->message_count, 84u);  // SOURCE.md: 84 data packets, no position packets
  ASSERT_EQ(run_to_completion({kCairn.string(), "record-info", "--json", out.string()}, dir / "info"), 0);
  const nlohmann::json info = nlohmann::json::parse(read_file(dir / "info.out"));
  EXPECT_EQ(info["messages"].get<int>(), 84);
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", kProfile.string(), "--replay", out.string(), "--lockstep",
                               "--output-dir", (dir / "out").string()},
                              dir / "replay"),
            0);
  const nlohmann::json s = read_json(dir / "out/summary.json");
  EXPECT_EQ(s["lidar"]["decode.vlp16"]["packets"].get<int>(), 84);
  EXPECT_EQ(s["lidar"]["decode.vlp16"]["decode_errors"].get<int>(), 0);
}

}  // namespace
}  // namespace cairn::testing
