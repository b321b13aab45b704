#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/config_error.h"
#include "cairn/drivers/can/candump_log_source.h"
#include "cairn/drivers/can/candump_log_writer.h"
#include "cairn/drivers/can/canopen_cob_id.h"
#include "cairn/drivers/can/track_encoder_decoder.h"

namespace cairn::drivers {
namespace {

CanFrame data_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (const std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

void put_i32_le(CanFrame& f, std::size_t offset, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) f.data[offset + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

TEST(CanSignal, ReadsLittleAndBigEndianSignedAndUnsigned) {
  const std::array<std::uint8_t, 8> payload = {0xE8, 0x03, 0x00, 0x00, 0xFE, 0xFF, 0x12, 0x34};
  CanSignalSpec s;
  s.offset_bytes = 0;
  s.length_bytes = 4;
  EXPECT_EQ(*read_signal_raw(s, payload), 1000);
  s.offset_bytes = 4;
  s.length_bytes = 2;
  EXPECT_EQ(*read_signal_raw(s, payload), -2);
  s.is_signed = false;
  EXPECT_EQ(*read_signal_raw(s, payload), 0xFFFE);
  s.offset_bytes = 6;
  s.byte_order = ByteOrder::kBigEndian;
  EXPECT_EQ(*read_signal_raw(s, payload), 0x1234);
  s.offset_bytes = 7;
  const auto too_short = read_signal_raw(s, payload);
  ASSERT_FALSE(too_short.ok());
  EXPECT_NE(too_short.error().message.find("payload of 8 bytes"), std::string::npos);
}

TEST(CanSignal, WriteSaturatesAndRoundTrips) {
  std::array<std::uint8_t, 8> payload{};
  CanSignalSpec s;
  s.length_bytes = 2;
  auto sat = write_signal_raw(s, 40000, payload);
  ASSERT_TRUE(sat.ok());
  EXPECT_TRUE(*sat);
  EXPECT_EQ(*read_signal_raw(s, payload), 32767);
  s.byte_order = ByteOrder::kBigEndian;
  s.offset_bytes = 3;
  ASSERT_FALSE(*write_signal_raw(s, -1234, payload));
  EXPECT_EQ(payload[3], 0xFB);
  EXPECT_EQ(payload[4], 0x2E);
  EXPECT_EQ(*read_signal_raw(s, payload), -1234);
}

TEST(CounterUnwrapper, FollowsWrapsInBothDirections) {
  CounterUnwrapper u16(16);
  EXPECT_EQ(u16.unwrap(65530), 65530);
  EXPECT_EQ(u16.unwrap(4), 65540);
  EXPECT_EQ(u16.unwrap(65535), 65535);
  CounterUnwrapper i32(32);
  EXPECT_EQ(i32.unwrap(2147483000), 2147483000);
  EXPECT_EQ(i32.unwrap(-2147483000), 2147483000LL + 1296);  // INT32 overflow forward
  EXPECT_EQ(i32.unwrap(2147483000), 2147483000);            // and back
}

TEST(CanopenCobId, ClassifiesThePredefinedConnectionSet) {
  EXPECT_EQ(classify_canopen_cob_id(0x185, false).function, CanopenFunction::kTpdo1);
  EXPECT_EQ(classify_canopen_cob_id(0x185, false).node_id, 5);
  EXPECT_EQ(classify_canopen_cob_id(0x080, false).function, CanopenFunction::kSync);
  EXPECT_EQ(classify_canopen_cob_id(0x081, false).function, CanopenFunction::kEmcy);
  EXPECT_EQ(classify_canopen_cob_id(0x4FF, false).function, CanopenFunction::kTpdo4);
  EXPECT_EQ(classify_canopen_cob_id(0x501, false).function, CanopenFunction::kRpdo4);
  EXPECT_EQ(classify_canopen_cob_id(0x585, false).function, CanopenFunction::kSdoResponse);
  EXPECT_EQ(classify_canopen_cob_id(0x605, false).function, CanopenFunction::kSdoRequest);
  EXPECT_EQ(classify_canopen_cob_id(0x705, false).function, CanopenFunction::kHeartbeat);
  EXPECT_EQ(classify_canopen_cob_id(0x000, false).function, CanopenFunction::kNmt);
  EXPECT_EQ(classify_canopen_cob_id(0x180, false).function, CanopenFunction::kNotCanopen);
  EXPECT_EQ(classify_canopen_cob_id(0x185, true).function, CanopenFunction::kNotCanopen);
  EXPECT_EQ(canopen_tpdo_cob_id(1, 5), 0x185U);
  EXPECT_EQ(canopen_rpdo_cob_id(2, 5), 0x305U);
}

constexpr const char* kCanopenYaml = R"(preset: canopen_tpdo
canopen_tpdo:
  left_node_id: 1
  right_node_id: 2
  tpdo: 1
  velocity_unit: counts_per_s
  counts_per_motor_rev: 4096
  gear_ratio: 30
  sprocket_radius_m: 0.1
  right_inverted: true
  heartbeat_timeout_s: 0.2
)";

TrackEncoderConfig config_from(const std::string& yaml) {
  ConfigMap map = ConfigMap::load_string(yaml, "encoders.yaml");
  TrackEncoderConfig config = read_track_encoder_config(map);
  map.finish();
  return config;
}

TEST(TrackEncoderConfig, CanopenPresetMapsPositionAndVelocityOfBothNodes) {
  const TrackEncoderConfig c = config_from(kCanopenYaml);
  const double scale = 2.0 * std::numbers::pi * 0.1 / (4096.0 * 30.0);
  EXPECT_EQ(c.left.velocity.can_id, 0x181U);
  EXPECT_EQ(c.right.velocity.can_id, 0x182U);
  EXPECT_EQ(c.left.velocity.offset_bytes, 4);
  ASSERT_TRUE(c.left.position.has_value());
  EXPECT_EQ(c.left.position->offset_bytes, 0);
  EXPECT_TRUE(c.left.position->counter_wrap);
  EXPECT_DOUBLE_EQ(c.left.velocity.scale, scale);
  EXPECT_DOUBLE_EQ(c.right.velocity.scale, -scale);
  ASSERT_TRUE(c.canopen.has_value());
  EXPECT_EQ(c.canopen->heartbeat_timeout, Duration::milliseconds(200));
}

TEST(TrackEncoderConfig, CustomSignalsReadHexIdsAndOptions) {
  const TrackEncoderConfig c = config_from(R"(preset: custom
left:
  velocity: {id: 0x18FF0001, extended: true, offset_bytes: 0, length_bytes: 2, byte_order: big, signed: true, scale: 0.001}
  position: {id: 0x18FF0002, extended: true, offset_bytes: 0, length_bytes: 2, signed: false}
right:
  velocity: {id: 385, offset_bytes: 2, length_bytes: 2, scale: 0.001}
)");
  EXPECT_EQ(c.left.velocity.can_id, 0x18FF0001U);
  EXPECT_TRUE(c.left.velocity.extended);
  EXPECT_EQ(c.left.velocity.byte_order, ByteOrder::kBigEndian);
  ASSERT_TRUE(c.left.position);
  EXPECT_TRUE(c.left.position->counter_wrap);
  EXPECT_FALSE(c.left.position->is_signed);
  EXPECT_EQ(c.right.velocity.can_id, 385U);
  EXPECT_FALSE(c.right.position);
  EXPECT_FALSE(c.canopen);
}

std::string config_error(const std::string& yaml) {
  try {
    config_from(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

TEST(TrackEncoderConfig, RejectsBadValuesWithTheirPosition) {
  std::string yaml = kCanopenYaml;
  const std::string same = config_error(std::string(yaml).replace(yaml.find("right_node_id: 2"), 16, "right_node_id: 1"));
  EXPECT_NE(same.find("encoders.yaml:4:"), std::string::npos) << same;
  EXPECT_NE(same.find("equal"), std::string::npos) << same;
  const std::string unknown = config_error(yaml + "  gear: 3\n");
  EXPECT_NE(unknown.find("unknown key 'gear'"), std::string::npos) << unknown;
  const std::string wide = config_error(R"(preset: custom
left:
  velocity: {id: 0x800, offset_bytes: 0, scale: 1}
right:
  velocity: {id: 0x182, offset_bytes: 0, scale: 1}
)");
  EXPECT_NE(wide.find("encoders.yaml:3:"), std::string::npos) << wide;
  EXPECT_NE(wide.find("extended: true"), std::string::npos) << wide;
  const std::string no_rev = config_error(std::string(yaml).replace(yaml.find("  counts_per_motor_rev: 4096\n"), 28, ""));
  EXPECT_NE(no_rev.find("counts_per_motor_rev"), std::string::npos) << no_rev;
}

// A generated CANopen bus: SYNC every 10 ms, then TPDO1 of node 1 (left) and 2 (right) with 0x6064
// position (starting just below INT32_MAX so it wraps) and 0x606C velocity; heartbeats every 100 ms,
// node 2 falls silent at t = 1 s. Written as a candump log and replayed through the log source.
struct GeneratedBus {
  std::vector<std::int64_t> left_ticks;   // continuous (int64) truth per cycle
  std::vector<std::int64_t> right_ticks;
  std::vector<std::int32_t> left_counts_s;
  std::vector<std::int32_t> right_counts_s;
  std::vector<Time> sync_times;
};

GeneratedBus write_generated_log(const std::filesystem::path& path, int cycles) {
  GeneratedBus bus;
  auto writer = CandumpLogWriter::create(path);
  EXPECT_TRUE(writer.ok());
  const Time t0 = Time::from_ns(1'700'000'000'000'000'000);
  std::int64_t left = 2147483647LL - 20000;
  std::int64_t right = -2147483648LL + 15000;
  for (int k = 0; k < cycles; ++k) {
    const Time sync = t0 + Duration::milliseconds(10) * k;
    EXPECT_TRUE((*writer)->write(sync, "can0", data_frame(0x080, {})).ok());
    const auto left_v = static_cast<std::int32_t>(300000 + 1000 * (k % 7));  // counts/s, forward
    const auto right_v = static_cast<std::int32_t>(-250000 - 500 * (k % 5));  // inverted controller
    left += left_v / 100;
    right += right_v / 100;
    CanFrame l = data_frame(0x181, {0, 0, 0, 0, 0, 0, 0, 0});
    put_i32_le(l, 0, static_cast<std::int32_t>(static_cast<std::uint32_t>(left)));
    put_i32_le(l, 4, left_v);
    CanFrame r = data_frame(0x182, {0, 0, 0, 0, 0, 0, 0, 0});
    put_i32_le(r, 0, static_cast<std::int32_t>(static_cast<std::uint32_t>(right)));
    put_i32_le(r, 4, right_v);
    EXPECT_TRUE((*writer)->write(sync + Duration::microseconds(400), "can0", l).ok());
    EXPECT_TRUE((*writer)->write(sync + Duration::microseconds(650), "can0", r).ok());
    if (k % 10 == 5) {
      EXPECT_TRUE((*writer)->write(sync + Duration::microseconds(800), "can0", data_frame(0x701, {0x05})).ok());
      if (k < 100) {
        EXPECT_TRUE((*writer)->write(sync + Duration::microseconds(900), "can0", data_frame(0x702, {0x05})).ok());
      }
    }
    EXPECT_TRUE((*writer)->write(sync + Duration::microseconds(950), "can0", data_frame(0x123, {0xAA})).ok());
    bus.left_ticks.push_back(left);
    bus.right_ticks.push_back(right);
    bus.left_counts_s.push_back(left_v);
    bus.right_counts_s.push_back(right_v);
    bus.sync_times.push_back(sync);
  }
  EXPECT_TRUE((*writer)->flush().ok());
  return bus;
}

TEST(TrackEncoderDecoder, CanopenTpdoLogDecodesVelocityPositionWrapAndHeartbeatTimeout) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("cairn_canopen_" + std::to_string(::getpid()) + ".log");
  constexpr int kCycles = 150;
  const GeneratedBus bus = write_generated_log(path, kCycles);
  const TrackEncoderConfig config = config_from(kCanopenYaml);
  const double scale = 2.0 * std::numbers::pi * 0.1 / (4096.0 * 30.0);

  auto source = CandumpLogSource::open(path);
  ASSERT_TRUE(source.ok());
  TrackEncoderDecoder decoder(config, bus.sync_times.front());
  std::vector<TrackEncoderSample> samples;
  bool right_alive_at_1_1s = true;
  bool left_alive_at_end = false;
  while (true) {
    auto next = (*source)->next();
    ASSERT_TRUE(next.ok()) << next.error().message;
    if (!next->has_value()) break;
    auto sample = decoder.decode((*next)->wire, (*next)->log_time);
    ASSERT_TRUE(sample.ok()) << sample.error().message;
    decoder.update((*next)->log_time);
    if (*sample) samples.push_back(**sample);
    const auto since_start = (*next)->log_time - bus.sync_times.front();
    if (since_start > Duration::milliseconds(1300) && since_start < Duration::milliseconds(1310)) {
      right_alive_at_1_1s = decoder.heartbeat_monitor()->node(2)->health == NodeHealth::kAlive;
      left_alive_at_end = decoder.heartbeat_monitor()->node(1)->health == NodeHealth::kAlive;
    }
  }
  std::filesystem::remove(path);
  ASSERT_EQ(samples.size(), static_cast<std::size_t>(kCycles));
  for (int k = 0; k < kCycles; ++k) {
    SCOPED_TRACE(k);
    const TrackEncoderSample& s = samples[static_cast<std::size_t>(k)];
    EXPECT_NEAR(s.left_velocity_m_s, bus.left_counts_s[k] * scale, 1e-12);
    EXPECT_NEAR(s.right_velocity_m_s, -bus.right_counts_s[k] * scale, 1e-12);
    EXPECT_GT(s.right_velocity_m_s, 0.0) << "right controller is inverted: forward must be positive";
    ASSERT_TRUE(s.left_ticks && s.right_ticks);
    EXPECT_EQ(*s.left_ticks, bus.left_ticks[k]);
    EXPECT_EQ(*s.right_ticks, bus.right_ticks[k]);
    ASSERT_TRUE(s.device_time);
    EXPECT_EQ(*s.device_time, bus.sync_times[k]);
    EXPECT_EQ(s.receive_time, bus.sync_times[k] + Duration::microseconds(650));
  }
  EXPECT_GT(bus.left_ticks.back(), 2147483647LL) << "the generated left position must wrap INT32_MAX";
  EXPECT_LT(bus.right_ticks.front(), -2147483648LL + 15000);
  const NodeStatus* right = decoder.heartbeat_monitor()->node(2);
  ASSERT_NE(right, nullptr);
  EXPECT_FALSE(right_alive_at_1_1s) << "node 2's last heartbeat is at 0.95 s, timeout 0.2 s";
  EXPECT_TRUE(left_alive_at_end);
  EXPECT_EQ(right->health, NodeHealth::kTimedOut);
  EXPECT_EQ(right->state, CanopenNmtState::kOperational);
  EXPECT_EQ(right->timeouts, 1U);
  EXPECT_EQ(decoder.heartbeat_monitor()->node(1)->health, NodeHealth::kAlive);
  EXPECT_FALSE(decoder.heartbeat_monitor()->all_operational());
  EXPECT_EQ(decoder.stats().sync_frames, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(decoder.stats().ignored_frames, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(decoder.stats().unpaired, 0U);
}

TEST(TrackEncoderDecoder, MissingHalfIsCountedAndShortFrameRejected) {
  TrackEncoderDecoder decoder(config_from(kCanopenYaml));
  CanFrame l = data_frame(0x181, {0, 0, 0, 0, 0x10, 0, 0, 0});
  EXPECT_FALSE(decoder.decode(data_frame(0x080, {}), Time::from_ns(0)).value().has_value());
  EXPECT_FALSE(decoder.decode(l, Time::from_ns(1)).value().has_value());
  EXPECT_FALSE(decoder.decode(data_frame(0x080, {}), Time::from_ns(10)).value().has_value());
  EXPECT_EQ(decoder.stats().unpaired, 1U);
  const auto short_frame = decoder.decode(data_frame(0x182, {1, 2, 3}), Time::from_ns(11));
  ASSERT_FALSE(short_frame.ok());
  EXPECT_NE(short_frame.error().message.find("right track"), std::string::npos) << short_frame.error().message;
  EXPECT_EQ(decoder.stats().rejected_short, 1U);
  const std::array<std::byte, 5> garbage{};
  EXPECT_FALSE(decoder.decode(std::span<const std::byte>(garbage), Time::from_ns(12)).ok());
  EXPECT_EQ(decoder.stats().rejected_wire, 1U);
}

TEST(CanopenHeartbeatMonitor, NeverSeenNodeTimesOutFromSupervisionStart) {
  CanopenHeartbeatMonitor monitor({3}, Duration::milliseconds(150), Time::from_ns(0));
  monitor.update(Time::from_ns(0) + Duration::milliseconds(100));
  EXPECT_EQ(monitor.node(3)->health, NodeHealth::kNeverSeen);
  monitor.update(Time::from_ns(0) + Duration::milliseconds(151));
  EXPECT_EQ(monitor.node(3)->health, NodeHealth::kTimedOut);
  EXPECT_TRUE(monitor.on_frame(data_frame(0x703, {0x7F}), Time::from_ns(0) + Duration::milliseconds(200)));
  EXPECT_EQ(monitor.node(3)->health, NodeHealth::kAlive);
  EXPECT_EQ(monitor.node(3)->state, CanopenNmtState::kPreOperational);
  EXPECT_FALSE(monitor.all_operational());
  EXPECT_FALSE(monitor.on_frame(data_frame(0x704, {0x05}), Time::from_ns(0)));
}

}  // namespace
}  // namespace cairn::drivers
