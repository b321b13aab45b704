// cairnd decodes Xsens serial bytes and CANopen track encoder frames on their own stage threads, from a
// recording (lockstep replay) exactly as from live devices; a live CAN source reports why it cannot open.

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"
#include "process_runner.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;
using cairn::testing::fresh_temp_dir;
using cairn::testing::read_file;
using cairn::testing::run_to_completion;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kXsensStream = fs::path(CAIRN_SHARED_DATA_DIR) / "xsens-mtdata2-einride/1/output.bin";

constexpr const char* kProfile = R"yaml(description: "Xsens MTi and CANopen tracks (integration test)"
sources:
  - name: imu
    device: xsens_mti
    serial: {device_path: /dev/ttyUSB9, baud_rate: 921600}
    expected_rate_hz: 100
  - name: tracks
    device: canopen_track_encoders
    can: {interface: vcan7}
    expected_rate_hz: 200
    track_encoders:
      preset: canopen_tpdo
      canopen_tpdo: {left_node_id: 1, right_node_id: 2, tpdo: 1, velocity_unit: counts_per_s, counts_per_motor_rev: 4096, gear_ratio: 30, sprocket_radius_m: 0.1}
realtime: {enabled: false}
)yaml";

std::vector<std::byte> read_bytes(const fs::path& path) {
  const std::string text = read_file(path);
  std::vector<std::byte> out(text.size());
  std::memcpy(out.data(), text.data(), text.size());
  return out;
}

std::vector<std::byte> wire(std::uint32_t id, std::vector<std::uint8_t> payload) {
  drivers::CanFrame frame;
  frame.id = id;
  frame.len = static_cast<std::uint8_t>(payload.size());
  std::copy(payload.begin(), payload.end(), frame.data.begin());
  std::vector<std::byte> out(16);
  const auto size = drivers::encode_wire_frame(frame, out);
  EXPECT_TRUE(size.ok());
  return out;
}

std::vector<std::uint8_t> le32(std::int32_t a, std::int32_t b) {
  std::vector<std::uint8_t> out(8);
  for (int i = 0; i < 4; ++i) {
    out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(a) >> (8 * i));
    out[static_cast<std::size_t>(4 + i)] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(b) >> (8 * i));
  }
  return out;
}

// The recording: the Xsens capture cut into 100-byte read() chunks spread over its 1 s (100 Hz), and
// 100 CANopen SYNC cycles (10 ms) with both TPDOs and a heartbeat of each node every 100 ms.
struct Recording {
  std::size_t xsens_chunks = 0;
  int sync_cycles = 0;
};

Recording write_recording(const fs::path& profile_path, const fs::path& mcap) {
  const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
  const daemon::RawStreamTable streams(profile);
  daemon::RawRecordingWriter writer(mcap, profile, streams, /*deterministic=*/true);
  const auto imu = streams.find_by_topic("/imu/data");
  const auto tracks = streams.find_by_topic("/tracks/data");
  EXPECT_TRUE(imu && tracks) << "stream topics changed";
  Recording r;
  const std::vector<std::byte> bytes = read_bytes(kXsensStream);
  const Time t0 = Time::from_seconds(1000.0);
  // Interleave by time: serial chunk k arrives at t0 + (k+1)·100 bytes / (bytes per second) + 300 µs.
  const double bytes_per_s = static_cast<double>(bytes.size());
  std::size_t offset = 0;
  int cycle = 0;
  while (offset < bytes.size() || cycle < 100) {
    const Time serial_time =
        t0 + Duration::seconds(static_cast<double>(offset + 100) / bytes_per_s) + Duration::microseconds(300);
    const Time can_time = t0 + Duration::milliseconds(10) * cycle + Duration::microseconds(150);
    if (offset < bytes.size() && (cycle >= 100 || serial_time <= can_time)) {
      const std::size_t n = std::min<std::size_t>(100, bytes.size() - offset);
      writer.write(*imu, serial_time, std::span<const std::byte>(bytes).subspan(offset, n));
      offset += n;
      ++r.xsens_chunks;
      continue;
    }
    writer.write(*tracks, can_time, wire(0x080, {}));
    writer.write(*tracks, can_time + Duration::microseconds(200), wire(0x181, le32(1000 * cycle, 4096)));
    writer.write(*tracks, can_time + Duration::microseconds(400), wire(0x182, le32(-1000 * cycle, -4096)));
    if (cycle % 10 == 0) {
      writer.write(*tracks, can_time + Duration::microseconds(600), wire(0x701, {0x05}));
      writer.write(*tracks, can_time + Duration::microseconds(800), wire(0x702, {0x05}));
    }
    ++cycle;
    ++r.sync_cycles;
  }
  writer.close();
  return r;
}

TEST(DaemonLiveSources, ReplayDecodesXsensImuSamplesAndCanTrackEncodersWithoutErrors) {
  if (!fs::exists(kXsensStream)) GTEST_SKIP() << "missing " << kXsensStream;
  const fs::path dir = fresh_temp_dir("daemon_live_sources_replay");
  const fs::path profile = dir / "imu-tracks.yaml";
  std::ofstream(profile) << kProfile;
  const Recording recording = write_recording(profile, dir / "input.mcap");

  const int status = run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay",
                                        (dir / "input.mcap").string(), "--lockstep", "--no-map", "--output-dir",
                                        (dir / "out").string()},
                                       dir / "cairnd", std::chrono::seconds(30));
  ASSERT_EQ(status, 0) << read_file(dir / "cairnd.err");
  const nlohmann::json s = nlohmann::json::parse(read_file(dir / "out/summary.json"));

  const nlohmann::json& imu = s.at("imu").at("decode.imu");
  EXPECT_EQ(imu.at("chunks").get<std::size_t>(), recording.xsens_chunks);
  EXPECT_EQ(imu.at("mtdata2").get<int>(), 100) << imu.dump(2);  // 100 messages in set 1
  // Set 1 interleaves 4 GNSS-only messages (GNSSPVTData at 4 Hz) that carry no inertial data.
  EXPECT_EQ(imu.at("without_imu").get<int>(), 4) << imu.dump(2);
  EXPECT_EQ(imu.at("samples").get<int>(), 96) << imu.dump(2);
  EXPECT_EQ(imu.at("decode_errors").get<int>(), 0) << imu.dump(2);
  EXPECT_EQ(imu.at("skipped_bytes").get<int>(), 0) << imu.dump(2);
  EXPECT_TRUE(imu.at("errors_by_reason").empty());
  // SampleTimeFine runs at 10 kHz and the chunks arrive at the byte rate: offset found, no resets.
  EXPECT_EQ(imu.at("clock").at("resets").get<int>(), 0);

  const nlohmann::json& m = s.at("measurements").at("imu");
  EXPECT_EQ(m.at("samples").get<int>(), 96);
  EXPECT_EQ(m.at("device_clock_samples").get<int>(), 96);
  EXPECT_NEAR(m.at("rate_hz").get<double>(), 100.0, 10.0) << m.dump(2);

  const nlohmann::json& tracks = s.at("track_encoders").at("decode.tracks");
  EXPECT_EQ(tracks.at("samples").get<int>(), recording.sync_cycles) << tracks.dump(2);
  EXPECT_EQ(tracks.at("decode_errors").get<int>(), 0) << tracks.dump(2);
  EXPECT_EQ(tracks.at("unpaired").get<int>(), 0);
  EXPECT_TRUE(tracks.at("all_operational").get<bool>()) << tracks.dump(2);
  ASSERT_EQ(tracks.at("nodes").size(), 2U);
  EXPECT_EQ(tracks.at("nodes")[0].at("timeouts").get<int>(), 0);
  EXPECT_EQ(s.at("measurements").at("tracks").at("samples").get<int>(), recording.sync_cycles);
  // Nothing was dropped anywhere: IMU and encoder queues are never-drop.
  for (const auto& [name, q] : s.at("queues").items()) EXPECT_EQ(q.at("dropped").get<int>(), 0) << name;
}

TEST(DaemonLiveSources, LockstepReplayOfMeasurementsIsReproducible) {
  if (!fs::exists(kXsensStream)) GTEST_SKIP() << "missing " << kXsensStream;
  const fs::path dir = fresh_temp_dir("daemon_live_sources_repro");
  const fs::path profile = dir / "imu-tracks.yaml";
  std::ofstream(profile) << kProfile;
  write_recording(profile, dir / "input.mcap");
  std::array<std::string, 2> summaries;
  for (int run = 0; run < 2; ++run) {
    const fs::path out = dir / ("out" + std::to_string(run));
    ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay",
                                 (dir / "input.mcap").string(), "--lockstep", "--no-map", "--output-dir", out.string()},
                                dir / ("cairnd" + std::to_string(run)), std::chrono::seconds(30)),
              0);
    nlohmann::json s = nlohmann::json::parse(read_file(out / "summary.json"));
    summaries[static_cast<std::size_t>(run)] = s.at("imu").dump() + s.at("track_encoders").dump() + s.at("measurements").dump();
  }
  EXPECT_EQ(summaries[0], summaries[1]);
}

// A VLP-16 on the tilted actuated mount whose angle comes from GPIO index pulses (one rising edge per
// turn, a falling edge half-way that must be ignored), replayed: the GPIO stage hands the pulses to the
// lidar stage, which assembles a sweep per half turn from the first pulse on.
constexpr const char* kActuatedProfile = R"yaml(description: "VLP-16 on a GPIO-indexed spinning mount (integration test)"
sources:
  - name: vlp16
    device: velodyne_vlp16
    udp:
      streams:
        - {name: data, port: 2368}
        - {name: position, port: 8308}
    expected_rate_hz: 754
    mount: {translation_m: [0.1, 0.0, 0.55], rotation_rpy_deg: [0.0, 45.0, 0.0]}
    actuated_mount:
      tilt_deg: 45
      nominal_rate_hz: 2.0
      angle_source: gpio_index_pulse
      index_source: actuator_index
      sweep_turns: 0.5
  - name: actuator_index
    device: gpio_index_pulse
    gpio: {chip: gpiochip0, line: 17, edge: rising}
    expected_rate_hz: 2
    queue: {depth: 64, overflow: never_drop}
realtime: {enabled: false}
)yaml";

TEST(DaemonLiveSources, GpioIndexPulsesDriveTheActuatedSweepAssembly) {
  const fs::path dir = fresh_temp_dir("daemon_live_sources_gpio");
  const fs::path profile_path = dir / "actuated.yaml";
  std::ofstream(profile_path) << kActuatedProfile;
  const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
  const daemon::RawStreamTable streams(profile);
  const auto data = streams.find_by_topic("/vlp16/data");
  const auto position = streams.find_by_topic("/vlp16/position");
  const auto pulses = streams.find_by_topic("/actuator_index/data");
  ASSERT_TRUE(data && position && pulses) << "stream topics changed";
  drivers::Vlp16RoomGeneratorOptions room;
  room.duration_s = 1.6;
  const Time t0 = room.start_time;
  int rising = 0;
  {
    daemon::RawRecordingWriter writer(dir / "input.mcap", profile, streams, /*deterministic=*/true);
    // Edges every 0.25 s from 0.1 s: rising at 0.1, 0.6, 1.1 s (one per 0.5 s turn), falling between.
    std::vector<std::pair<Time, bool>> edges;
    for (int k = 0; k < 6; ++k) edges.emplace_back(t0 + Duration::seconds(0.1 + 0.25 * k), k % 2 == 0);
    std::size_t next_edge = 0;
    const auto write_edges_until = [&](Time t) {
      while (next_edge < edges.size() && edges[next_edge].first <= t) {
        drivers::GpioEdgeRecord record;
        record.edge.event_time = edges[next_edge].first;
        record.edge.receive_time = edges[next_edge].first + Duration::microseconds(40);
        record.edge.line = 17;
        record.edge.direction = edges[next_edge].second ? GpioEdge::Direction::kRising : GpioEdge::Direction::kFalling;
        std::array<std::byte, 32> bytes{};
        ASSERT_TRUE(drivers::encode_gpio_edge_record(record, bytes).ok());
        writer.write(*pulses, record.edge.receive_time, bytes);
        rising += edges[next_edge].second ? 1 : 0;
        ++next_edge;
      }
    };
    drivers::Vlp16RoomGenerator::generate(room, [&](Time receive, std::uint16_t port, std::span<const std::byte> payload) {
      write_edges_until(receive);
      writer.write(port == room.data_port ? *data : *position, receive, payload);
    });
    write_edges_until(Time::max());
    writer.close();
  }
  ASSERT_EQ(rising, 3);
  const int status = run_to_completion({kCairnd.string(), "--config", profile_path.string(), "--replay",
                                        (dir / "input.mcap").string(), "--lockstep", "--no-map", "--output-dir",
                                        (dir / "out").string()},
                                       dir / "cairnd", std::chrono::seconds(30));
  ASSERT_EQ(status, 0) << read_file(dir / "cairnd.err");
  const nlohmann::json s = nlohmann::json::parse(read_file(dir / "out/summary.json"));
  const nlohmann::json& gpio = s.at("gpio").at("decode.actuator_index");
  EXPECT_EQ(gpio.at("records").get<int>(), 6) << gpio.dump(2);
  EXPECT_EQ(gpio.at("pulses").get<int>(), 3) << gpio.dump(2);
  EXPECT_EQ(gpio.at("other_direction").get<int>(), 3) << gpio.dump(2);
  EXPECT_EQ(gpio.at("decode_errors").get<int>(), 0);
  const nlohmann::json& lidar = s.at("lidar").at("decode.vlp16");
  const nlohmann::json& actuated = lidar.at("actuated");
  EXPECT_EQ(actuated.at("index_pulses_accepted").get<int>(), 3) << lidar.dump(2);
  EXPECT_NEAR(actuated.at("period_s").get<double>(), 0.5, 1e-3) << lidar.dump(2);
  // Only the points before the first pulse (0.1 s of 754 packets/s x 384 points) have no angle.
  EXPECT_LE(actuated.at("points_without_angle").get<int>(), 80 * 384) << lidar.dump(2);
  EXPECT_GE(lidar.at("sweeps").get<int>(), 2) << lidar.dump(2);
  EXPECT_EQ(lidar.at("decode_errors").get<int>(), 0) << lidar.dump(2);
}

TEST(DaemonLiveSources, LiveCanSourceWithoutSocketCanReportsWhy) {
  const fs::path dir = fresh_temp_dir("daemon_live_sources_can");
  const fs::path profile = dir / "can-only.yaml";
  std::ofstream(profile) << R"yaml(description: "CAN only (integration test)"
sources:
  - name: tracks
    device: canopen_track_encoders
    can: {interface: vcan7}
    expected_rate_hz: 200
realtime: {enabled: false}
)yaml";
  const int status = run_to_completion(
      {kCairnd.string(), "--config", profile.string(), "--duration-s", "0.2", "--output-dir", (dir / "out").string()},
      dir / "cairnd", std::chrono::seconds(20));
  const std::string log = read_file(dir / "cairnd.err") + read_file(dir / "cairnd.out");
  EXPECT_EQ(status, 1) << log;  // its only source could not be opened
  EXPECT_NE(log.find("source 'tracks': SocketCAN not available: "), std::string::npos) << log;
  EXPECT_NE(log.find("vcan7"), std::string::npos) << log;
}

}  // namespace
}  // namespace cairn
