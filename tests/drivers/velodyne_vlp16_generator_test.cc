// Vlp16PacketEncoder ↔ VelodynePacketDecoder round trip, the synthetic room recording, and
// SweepAssembler on it (rotation cut, packet loss, time window, dual return).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"
#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"

namespace cairn::drivers {
namespace {

struct Emitted {
  Time receive_time;
  std::uint16_t port;
  std::vector<std::byte> bytes;
};

std::vector<Emitted> generate(const Vlp16RoomGeneratorOptions& o) {
  std::vector<Emitted> out;
  Vlp16RoomGenerator::generate(o, [&](Time t, std::uint16_t port, std::span<const std::byte> payload) {
    out.push_back({t, port, {payload.begin(), payload.end()}});
  });
  return out;
}

TEST(Vlp16PacketEncoder, RoundTripsRangesIntensitiesAzimuthsAndTimestamp) {
  Vlp16PacketContents c;
  c.timestamp_us_past_hour = 123456789;
  for (std::size_t b = 0; b < 12; ++b) c.block_azimuth_centideg[b] = static_cast<std::uint16_t>((35950 + 20 * b) % 36000);
  for (std::size_t f = 0; f < 24; ++f) {
    for (std::size_t l = 0; l < 16; ++l) {
      c.firings[f].range_m[l] = (f + l) % 7 == 0 ? 0.0F : 0.5F + 0.013F * static_cast<float>(f * 16 + l);
      c.firings[f].intensity[l] = static_cast<std::uint8_t>(f * 10 + l);
    }
  }
  std::array<std::byte, 1206> packet{};
  Vlp16PacketEncoder::encode(c, packet);
  std::array<std::byte, 1206> again{};
  Vlp16PacketEncoder::encode(c, again);
  EXPECT_EQ(packet, again);
  EXPECT_EQ(packet[0], std::byte{0xFF});
  EXPECT_EQ(packet[1], std::byte{0xEE});
  EXPECT_EQ(packet[1204], std::byte{0x37});
  EXPECT_EQ(packet[1205], std::byte{0x22});

  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> pts;
  auto info = decoder.decode(packet, VelodyneReturnSelection::kAll, pts);
  ASSERT_TRUE(info.ok()) << info.error().message;
  EXPECT_EQ(info->timestamp_us_past_hour, 123456789U);
  std::size_t expected = 0;
  std::size_t i = 0;
  for (std::size_t f = 0; f < 24; ++f) {
    for (std::size_t l = 0; l < 16; ++l) {
      if (c.firings[f].range_m[l] == 0.0F) continue;
      ++expected;
      ASSERT_LT(i, pts.size());
      const VelodynePoint& p = pts[i++];
      EXPECT_EQ(p.laser_id, l);
      EXPECT_EQ(p.time_offset_ns, static_cast<std::int64_t>(f) * 55296 + static_cast<std::int64_t>(l) * 2304);
      EXPECT_NEAR(p.distance_m, c.firings[f].range_m[l], 0.001 + 1e-6);  // half of the 2 mm step
      EXPECT_EQ(p.intensity, c.firings[f].intensity[l]);
      if (f % 2 == 0 && l == 0) {
        EXPECT_NEAR(p.azimuth_deg, c.block_azimuth_centideg[f / 2] * 0.01, 1e-4);
      }
    }
  }
  EXPECT_EQ(pts.size(), expected);
  EXPECT_EQ(info->points_zero_range, 384U - expected);
}

TEST(Vlp16RoomGenerator, EmitsDeterministicPacketsAtVlp16Rates) {
  Vlp16RoomGeneratorOptions o;
  o.duration_s = 2.0;
  const auto a = generate(o);
  const auto b = generate(o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].bytes, b[i].bytes);
  }
  std::size_t data = 0;
  std::size_t position = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(a[i - 1].receive_time, a[i].receive_time);
    }
    if (a[i].port == 2368) {
      EXPECT_EQ(a[i].bytes.size(), 1206U);
      ++data;
    } else {
      EXPECT_EQ(a[i].port, 8308);
      ASSERT_EQ(a[i].bytes.size(), 512U);
      auto pos = decode_velodyne_position_packet(a[i].bytes);
      ASSERT_TRUE(pos.ok());
      EXPECT_FALSE(pos->nmea_present);
      ++position;
    }
  }
  EXPECT_EQ(data, 1507U);  // 753.5 packets/s
  EXPECT_EQ(position, 2U);
}

// Distance of a world point from the nearest scene surface (room shell, boxes, pillars).
double surface_distance(const Vlp16RoomGeneratorOptions& o, const Eigen::Vector3d& p) {
  double d = 1e9;
  for (int i = 0; i < 3; ++i) d = std::min({d, std::abs(p[i]), std::abs(p[i] - o.room_size_m[i])});
  for (const RoomBox& b : o.boxes) {
    const Eigen::Vector3d c = p.cwiseMax(b.min_m).cwiseMin(b.max_m);
    if ((c - p).norm() < 1e-9) {  // inside: distance to the nearest face
      for (int i = 0; i < 3; ++i) d = std::min({d, p[i] - b.min_m[i], b.max_m[i] - p[i]});
    } else {
      d = std::min(d, (c - p).norm());
    }
  }
  for (const RoomPillar& pl : o.pillars) d = std::min(d, std::abs((p.head<2>() - pl.center_m).norm() - pl.radius_m));
  return d;
}

TEST(Vlp16RoomGenerator, DecodedPointsLieOnSceneSurfacesAndSweepsHaveFullRotations) {
  Vlp16RoomGeneratorOptions o;
  o.duration_s = 1.05;
  o.sensor_start_yaw_deg = 30.0;
  const auto packets = generate(o);
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  SweepAssembler assembler;
  std::vector<std::size_t> sweep_points;
  std::vector<VelodynePoint> pts;
  const double yaw = o.sensor_start_yaw_deg * M_PI / 180.0;
  double worst = 0;
  std::size_t total = 0;
  for (const Emitted& e : packets) {
    if (e.port != 2368) continue;
    pts.clear();
    auto info = decoder.decode(e.bytes, VelodyneReturnSelection::kAll, pts);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->points_zero_range, 0U);  // closed room: every beam hits something
    for (const VelodynePoint& p : pts) {
      const Eigen::Vector3d w(std::cos(yaw) * p.x - std::sin(yaw) * p.y + o.sensor_start_m.x(),
                              std::sin(yaw) * p.x + std::cos(yaw) * p.y + o.sensor_start_m.y(), p.z + o.sensor_start_m.z());
      worst = std::max(worst, surface_distance(o, w));
      ++total;
    }
    assembler.add_packet(Time::from_ns(0), pts, [&](const PointCloud& cloud, const SweepStats& stats) {
      sweep_points.push_back(cloud.size());
      EXPECT_EQ(stats.gaps, 0U);
    });
  }
  EXPECT_LT(worst, 0.0015);  // 2 mm range quantization (±1 mm) plus float rounding
  ASSERT_GE(sweep_points.size(), 10U);
  for (std::size_t i = 1; i < sweep_points.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(sweep_points[i]), 753.5 * 384 / 10.0, 400.0) << "sweep " << i;  // ≈ 28,934
  }
  std::printf("room: %zu points, worst surface distance %.2e m, sweep sizes %zu..\n", total, worst, sweep_points[1]);
}

TEST(SweepAssembler, CountsPacketLossGapAndStillCutsAtTheCrossing) {
  Vlp16RoomGeneratorOptions o;
  o.duration_s = 0.35;
  const auto packets = generate(o);
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  SweepAssembler assembler;
  std::vector<SweepStats> sweeps;
  std::vector<Time> frame_times;
  std::vector<VelodynePoint> pts;
  std::size_t data_index = 0;
  for (const Emitted& e : packets) {
    if (e.port != 2368) continue;
    const std::size_t k = data_index++;
    if (k >= 100 && k < 110) continue;  // lose 10 packets in the second rotation
    pts.clear();
    auto info = decoder.decode(e.bytes, VelodyneReturnSelection::kAll, pts);
    ASSERT_TRUE(info.ok());
    const Time packet_time = o.start_time + Duration::nanoseconds(static_cast<std::int64_t>(k) * Vlp16RoomGenerator::kPacketPeriodNs);
    assembler.add_packet(packet_time, pts, [&](const PointCloud& cloud, const SweepStats& stats) {
      sweeps.push_back(stats);
      frame_times.push_back(cloud.frame_time);
      EXPECT_EQ(cloud.time_offsets_ns().front(), 0);
    });
  }
  ASSERT_EQ(sweeps.size(), 3U);  // cuts after rotations 1, 2, 3
  EXPECT_EQ(sweeps[0].gaps, 0U);
  EXPECT_EQ(sweeps[1].gaps, 1U);
  EXPECT_LT(sweeps[1].covered_deg, 340.0);
  EXPECT_GT(sweeps[2].covered_deg, 359.0);
  EXPECT_FALSE(sweeps[1].cut_by_time);
  EXPECT_NEAR((frame_times[2] - frame_times[1]).to_seconds(), 0.1, 0.002);
}

TEST(SweepAssembler, CutsByTimeWindow) {
  Vlp16RoomGeneratorOptions o;
  o.duration_s = 0.2;
  SweepAssemblerOptions so;
  so.cut = SweepAssemblerOptions::Cut::kTimeWindow;
  so.time_window = Duration::milliseconds(50);
  SweepAssembler assembler(so);
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> pts;
  std::vector<std::int64_t> spans;
  std::size_t k = 0;
  for (const Emitted& e : generate(o)) {
    if (e.port != 2368) continue;
    pts.clear();
    ASSERT_TRUE(decoder.decode(e.bytes, VelodyneReturnSelection::kAll, pts).ok());
    assembler.add_packet(Time::from_ns(static_cast<std::int64_t>(k++) * Vlp16RoomGenerator::kPacketPeriodNs), pts,
                         [&](const PointCloud& cloud, const SweepStats& stats) {
                           EXPECT_TRUE(stats.cut_by_time);
                           spans.push_back(cloud.time_offsets_ns().back());
                         });
  }
  ASSERT_EQ(spans.size(), 3U);
  for (std::int64_t s : spans) EXPECT_NEAR(static_cast<double>(s), 50e6, 10e3);
}

}  // namespace
}  // namespace cairn::drivers
