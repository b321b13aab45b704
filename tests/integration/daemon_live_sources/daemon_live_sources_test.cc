// cairnd decodes Xsens serial bytes, CANopen track encoder frames and Ouster IMU packets on their own
// stage threads, from a recording (lockstep replay) exactly as from live devices; a live CAN source
// reports why it cannot open.

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/drivers/pcap/pcap_reader.h"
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
// lidar stage, which assembles a sweep per half turn from the first pulse on, up to the end of the data.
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
  // One sweep per half turn (0.25 s) from the first pulse: 0.1–0.35, 0.35–0.6 (handed over once the 0.6 s
  // pulse is in), 0.6–0.85, 0.85–1.1 (after the 1.1 s pulse), then at the end of the replay the points
  // after the last pulse are placed with the extrapolated angle: 1.1–1.35 and 1.35–1.6, six in all.
  EXPECT_EQ(lidar.at("sweeps").get<int>(), 6) << lidar.dump(2);
  // The decoded packet times are arrival times, one packet period (1.3 ms) after the packet's first
  // firing, so the last packet ends just past 1.6 s: that sliver of the next half turn is not a sweep.
  EXPECT_EQ(actuated.at("partial_sweeps_discarded").get<int>(), 1) << lidar.dump(2);
  EXPECT_EQ(lidar.at("sweeps_dropped").get<int>(), 0) << lidar.dump(2);
  EXPECT_EQ(lidar.at("decode_errors").get<int>(), 0) << lidar.dump(2);
}

// --- Ouster IMU packets (real captures of ouster-sdk's test data) ---

const fs::path kOusterPcaps = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";

// UDP payloads of a classic little-endian libpcap file with Ethernet + IPv4 + UDP frames, by destination
// port: a parser of its own, so the expected counts do not come from the code under test.
std::vector<std::pair<std::uint16_t, std::vector<std::byte>>> udp_payloads(const fs::path& pcap) {
  const std::vector<std::byte> b = read_bytes(pcap);
  const auto u8 = [&b](std::size_t i) { return static_cast<std::uint32_t>(b.at(i)); };
  const auto le32 = [&](std::size_t i) { return u8(i) | u8(i + 1) << 8 | u8(i + 2) << 16 | u8(i + 3) << 24; };
  const auto be16 = [&](std::size_t i) { return static_cast<std::uint16_t>(u8(i) << 8 | u8(i + 1)); };
  std::vector<std::pair<std::uint16_t, std::vector<std::byte>>> out;
  EXPECT_EQ(le32(0), 0xa1b2c3d4U) << pcap;  // µs timestamps, little-endian
  EXPECT_EQ(le32(20), 1U) << pcap;          // Ethernet
  for (std::size_t at = 24; at + 16 <= b.size();) {
    const std::size_t frame = at + 16;
    const std::size_t length = le32(at + 8);
    at = frame + length;
    if (length < 42 || be16(frame + 12) != 0x0800 || u8(frame + 23) != 17) continue;  // IPv4 + UDP only
    const std::size_t udp = frame + 14 + 4 * (u8(frame + 14) & 0x0fU);
    const std::size_t udp_length = be16(udp + 4);
    const auto first = b.begin() + static_cast<std::ptrdiff_t>(udp + 8);
    out.emplace_back(be16(udp + 2), std::vector<std::byte>(first, first + static_cast<std::ptrdiff_t>(udp_length - 8)));
  }
  return out;
}

void put_f32(std::vector<std::byte>& packet, std::size_t offset, float value) {
  const auto bits = std::bit_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) packet[offset + i] = static_cast<std::byte>(bits >> (8 * i));
}

// Replays `mcap` in lockstep and returns summary.json.
nlohmann::json replay(const fs::path& dir, const fs::path& profile, const fs::path& mcap) {
  const int status = run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay", mcap.string(),
                                        "--lockstep", "--no-map", "--output-dir", (dir / "out").string()},
                                       dir / "cairnd", std::chrono::seconds(30));
  EXPECT_EQ(status, 0) << read_file(dir / "cairnd.err");
  return nlohmann::json::parse(read_file(dir / "out/summary.json"));
}

// Writes every datagram of `pcap` to the source's stream for its port (others skipped), at its capture
// time, and returns the last capture time.
Time write_pcap(daemon::RawRecordingWriter& writer, const fs::path& pcap,
                const std::map<std::uint16_t, std::uint16_t>& stream_of_port) {
  auto reader = drivers::PcapReader::open(pcap.string());
  EXPECT_TRUE(reader.ok()) << pcap;
  Time last = Time::from_seconds(0.0);
  const auto written = (*reader)->for_each([&](const drivers::UdpDatagram& d) {
    const auto stream = stream_of_port.find(d.dst_port);
    if (stream == stream_of_port.end()) return;
    writer.write(stream->second, d.capture_time, d.payload);
    last = d.capture_time;
  });
  EXPECT_TRUE(written.ok());
  return last;
}

TEST(DaemonLiveSources, OusterImuStreamOfALidarSourceIsDecodedToSamples) {
  const fs::path pcap = kOusterPcaps / "OS-0-32-U1_v2.2.0_1024x10.pcap";
  const fs::path metadata = kOusterPcaps / "OS-0-32-U1_v2.2.0_1024x10.json";
  if (!fs::exists(pcap) || !fs::exists(metadata)) GTEST_SKIP() << "missing " << pcap;
  const fs::path dir = fresh_temp_dir("daemon_live_sources_ouster_imu");
  const fs::path profile_path = dir / "ouster.yaml";
  std::ofstream(profile_path) << R"yaml(description: "Ouster OS0-32 with its IMU stream (integration test)"
sources:
  - name: os0
    device: ouster
    udp:
      streams:
        - {name: data, port: 7502}
        - {name: imu, port: 7503}
    expected_rate_hz: 740
    queue: {depth: 1024, overflow: never_drop}
    ouster: {metadata_path: ")yaml" << metadata.string() << R"yaml("}
    lidar: {min_range_m: 0.3, max_range_m: 50.0}
realtime: {enabled: false}
)yaml";
  // Expected: the LEGACY IMU packets of the capture (port 7503, 48 bytes), counted here.
  std::size_t imu_packets = 0;
  std::vector<std::byte> last_imu;
  for (const auto& [port, payload] : udp_payloads(pcap)) {
    if (port != 7503 || payload.size() != 48) continue;
    ++imu_packets;
    last_imu = payload;
  }
  ASSERT_EQ(imu_packets, 10U);  // SOURCE.md: 10 × 48 B

  const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
  const daemon::RawStreamTable streams(profile);
  const auto data = streams.find_by_topic("/os0/data");
  const auto imu = streams.find_by_topic("/os0/imu");
  ASSERT_TRUE(data && imu) << "stream topics changed";
  {
    daemon::RawRecordingWriter writer(dir / "input.mcap", profile, streams, /*deterministic=*/true);
    Time t = write_pcap(writer, pcap, {{7502, *data}, {7503, *imu}});
    // Malformed IMU packets after the capture, one per reason.
    std::vector<std::vector<std::byte>> bad(5, last_imu);
    bad[0].resize(47);                                                   // imu_bad_size
    bad[1].resize(49);                                                   // imu_bad_size
    put_f32(bad[2], 24, std::numeric_limits<float>::quiet_NaN());        // imu_non_finite_value
    put_f32(bad[3], 28, 100.0F);                                         // 100 g: imu_implausible_value
    std::fill(bad[4].begin() + 16, bad[4].begin() + 24, std::byte{0});  // gyro read time 0: imu_zero_timestamp
    for (const std::vector<std::byte>& packet : bad) writer.write(*imu, t += Duration::milliseconds(1), packet);
    writer.close();
  }
  const nlohmann::json s = replay(dir, profile_path, dir / "input.mcap");
  const nlohmann::json& lidar = s.at("lidar").at("decode.os0");
  EXPECT_EQ(lidar.at("packets").get<int>(), 64) << lidar.dump(2);  // the lidar stream is decoded as before
  EXPECT_EQ(lidar.at("other_packets").get<int>(), 0) << lidar.dump(2);
  const nlohmann::json& decoded = lidar.at("imu");
  EXPECT_EQ(decoded.at("packets").get<std::size_t>(), imu_packets + 5) << decoded.dump(2);
  EXPECT_EQ(decoded.at("samples").get<std::size_t>(), imu_packets) << decoded.dump(2);
  EXPECT_EQ(decoded.at("samples_lost").get<int>(), 0);
  EXPECT_EQ(decoded.at("decode_errors").get<int>(), 5) << decoded.dump(2);
  const nlohmann::json& reasons = decoded.at("errors_by_reason");
  EXPECT_EQ(reasons.value("imu_bad_size", 0), 2) << reasons.dump();
  EXPECT_EQ(reasons.value("imu_non_finite_value", 0), 1) << reasons.dump();
  EXPECT_EQ(reasons.value("imu_implausible_value", 0), 1) << reasons.dump();
  EXPECT_EQ(reasons.value("imu_zero_timestamp", 0), 1) << reasons.dump();
  // A static sensor: |a| is gravity in m/s² (1 g in the packet), |ω| a gyro bias of about 1 deg/s in rad/s.
  const nlohmann::json& a = decoded.at("acceleration_norm_m_s2");
  EXPECT_NEAR(a.at("mean").get<double>(), 9.81, 0.3) << decoded.dump(2);
  EXPECT_GT(a.at("min").get<double>(), 9.3) << decoded.dump(2);
  EXPECT_LT(a.at("max").get<double>(), 10.3) << decoded.dump(2);
  EXPECT_GT(decoded.at("angular_rate_max_rad_s").get<double>(), 0.005) << decoded.dump(2);
  EXPECT_LT(decoded.at("angular_rate_max_rad_s").get<double>(), 0.05) << decoded.dump(2);
  EXPECT_EQ(decoded.at("clock").at("resets").get<int>(), 0) << decoded.dump(2);

  const nlohmann::json& m = s.at("measurements").at("os0");
  EXPECT_EQ(m.at("kind").get<std::string>(), "imu");
  EXPECT_EQ(m.at("samples").get<std::size_t>(), imu_packets);
  EXPECT_EQ(m.at("device_clock_samples").get<std::size_t>(), imu_packets) << m.dump(2);
  EXPECT_NEAR(m.at("rate_hz").get<double>(), 100.0, 5.0) << m.dump(2);  // the OS IMU runs at 100 Hz
}

TEST(DaemonLiveSources, OusterImuOnlySourceDecodesAccel32Gyro32NmeaPackets) {
  // Zone-monitor firmware, IMU profile ACCEL32_GYRO32_NMEA, its IMU stream on port 7513.
  const fs::path pcap = kOusterPcaps / "imu_zm_no_lidar.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const fs::path dir = fresh_temp_dir("daemon_live_sources_ouster_imu_only");
  const fs::path profile_path = dir / "ouster-imu.yaml";
  std::ofstream(profile_path) << R"yaml(description: "Ouster IMU stream as its own source (integration test)"
sources:
  - name: os0_imu
    device: ouster
    udp:
      streams:
        - {name: imu, port: 7513}
    expected_rate_hz: 100
    queue: {depth: 1024, overflow: never_drop}
realtime: {enabled: false}
)yaml";
  // Expected: the measurements with their valid bit (status bit 0 at +10 of each 36-byte block after the
  // 32-byte header and the 100-byte NMEA block), counted here.
  std::size_t packets = 0;
  std::size_t valid = 0;
  std::vector<std::byte> last_imu;
  for (const auto& [port, payload] : udp_payloads(pcap)) {
    if (port != 7513) continue;
    ++packets;
    last_imu = payload;
    for (std::size_t at = 132; at + 36 + 32 <= payload.size(); at += 36) {
      valid += (static_cast<unsigned>(payload[at + 10]) & 1U) != 0 ? 1 : 0;
    }
  }
  ASSERT_EQ(packets, 8U);  // SOURCE.md: 8 × 452 B
  ASSERT_EQ(valid, 64U);

  const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
  const daemon::RawStreamTable streams(profile);
  const auto imu = streams.find_by_topic("/os0_imu/imu");
  ASSERT_TRUE(imu) << "stream topics changed";
  {
    daemon::RawRecordingWriter writer(dir / "input.mcap", profile, streams, /*deterministic=*/true);
    Time t = write_pcap(writer, pcap, {{7513, *imu}});
    std::vector<std::vector<std::byte>> bad(3, last_imu);
    bad[0].resize(453);               // imu_bad_size
    bad[1][0] = std::byte{1};         // a lidar packet type: imu_bad_packet_type
    for (std::size_t at = 132; at + 36 + 32 <= bad[2].size(); at += 36) bad[2][at + 10] = std::byte{0};  // 8 invalid
    for (const std::vector<std::byte>& packet : bad) writer.write(*imu, t += Duration::milliseconds(1), packet);
    writer.close();
  }
  const nlohmann::json s = replay(dir, profile_path, dir / "input.mcap");
  const nlohmann::json& decoded = s.at("imu").at("decode.os0_imu");
  EXPECT_EQ(decoded.at("packets").get<std::size_t>(), packets + 3) << decoded.dump(2);
  EXPECT_EQ(decoded.at("samples").get<std::size_t>(), valid) << decoded.dump(2);
  const nlohmann::json& reasons = decoded.at("errors_by_reason");
  EXPECT_EQ(reasons.value("imu_bad_size", 0), 1) << reasons.dump();
  EXPECT_EQ(reasons.value("imu_bad_packet_type", 0), 1) << reasons.dump();
  EXPECT_EQ(reasons.value("imu_invalid_measurement", 0), 8) << reasons.dump();
  EXPECT_EQ(decoded.at("decode_errors").get<int>(), 10) << decoded.dump(2);
  const nlohmann::json& a = decoded.at("acceleration_norm_m_s2");
  EXPECT_NEAR(a.at("mean").get<double>(), 9.81, 0.3) << decoded.dump(2);
  EXPECT_GT(a.at("min").get<double>(), 9.3) << decoded.dump(2);
  EXPECT_LT(a.at("max").get<double>(), 10.3) << decoded.dump(2);
  EXPECT_LT(decoded.at("angular_rate_max_rad_s").get<double>(), 0.1) << decoded.dump(2);
  EXPECT_EQ(s.at("measurements").at("os0_imu").at("samples").get<std::size_t>(), valid);
  EXPECT_EQ(s.at("measurements").at("os0_imu").at("device_clock_samples").get<std::size_t>(), valid);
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
