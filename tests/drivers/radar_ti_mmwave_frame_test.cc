// TI mmWave out-of-box demo frames (protocols.md §5.2). There is no real TI capture in shared data, so
// the golden frame below is written byte by byte from the spec table, independent of the encoder.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "cairn/drivers/radar/radar_point_cloud.h"
#include "cairn/drivers/radar/ti_mmwave_frame.h"
#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"

namespace cairn::drivers {
namespace {

std::vector<std::byte> bytes(std::initializer_list<int> v) {
  std::vector<std::byte> out;
  for (int b : v) out.push_back(static_cast<std::byte>(b));
  return out;
}

// 2 points, TLVs 1 (points), 2 (range profile, 4 bins), 7 (side info); 112 bytes padded to 128.
const std::vector<std::byte> kGolden = bytes({
    0x02, 0x01, 0x04, 0x03, 0x06, 0x05, 0x08, 0x07,  // magic
    0x00, 0x00, 0x06, 0x03,                          // version 3.6.0.0
    0x80, 0x00, 0x00, 0x00,                          // totalPacketLen 128
    0x43, 0x18, 0x0A, 0x00,                          // platform 0xA1843
    0x07, 0x00, 0x00, 0x00,                          // frameNumber 7
    0x78, 0x56, 0x34, 0x12,                          // timeCpuCycles 0x12345678
    0x02, 0x00, 0x00, 0x00,                          // numDetectedObj 2
    0x03, 0x00, 0x00, 0x00,                          // numTLVs 3
    0x00, 0x00, 0x00, 0x00,                          // subFrameNumber 0
    0x01, 0x00, 0x00, 0x00, 0x20, 0x00, 0x00, 0x00,  // TLV 1, 32 bytes
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40,  //   x 1.0, y 2.0
    0x00, 0x00, 0x00, 0xBF, 0x00, 0x00, 0x80, 0x3E,  //   z -0.5, v 0.25
    0x00, 0x00, 0xC0, 0xBF, 0x00, 0x00, 0x80, 0x40,  //   x -1.5, y 4.0
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0xBF,  //   z 0, v -1.0
    0x02, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00,  // TLV 2, 8 bytes
    0x00, 0x02, 0x00, 0x04, 0x01, 0x00, 0xFF, 0xFF,  //   512, 1024, 1, 65535
    0x07, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00,  // TLV 7, 8 bytes
    0x7B, 0x00, 0xD3, 0xFF,                          //   snr 123 (12.3 dB), noise -45 (-4.5 dB)
    0xFA, 0x00, 0x32, 0x00,                          //   snr 250 (25.0 dB), noise 50 (5.0 dB)
    0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F,  // padding to 128
    0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F,
});

TiMmwaveFrameContent golden_content() {
  TiMmwaveFrameContent c;
  c.frame_number = 7;
  c.time_cpu_cycles = 0x12345678;
  RadarDetection a;
  a.position_m = {1.0F, 2.0F, -0.5F};
  a.doppler_m_s = 0.25F;
  a.snr_db = 12.3F;
  a.noise_db = -4.5F;
  RadarDetection b;
  b.position_m = {-1.5F, 4.0F, 0.0F};
  b.doppler_m_s = -1.0F;
  b.snr_db = 25.0F;
  b.noise_db = 5.0F;
  c.detections = {a, b};
  c.range_profile = {512, 1024, 1, 65535};
  return c;
}

void set_u32(std::vector<std::byte>& b, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFF);
}

TEST(TiMmwaveFrame, DecodesHandBuiltFrameFieldByField) {
  ASSERT_EQ(kGolden.size(), 128U);
  TiMmwaveFrame f;
  ASSERT_EQ(decode_ti_mmwave_frame(kGolden, Time::from_ns(42), f), TiMmwaveFrameStatus::kOk);
  EXPECT_EQ(f.header.version, 0x03060000U);
  EXPECT_EQ(f.header.total_packet_length_bytes, 128U);
  EXPECT_EQ(f.header.platform, 0xA1843U);
  EXPECT_EQ(f.header.frame_number, 7U);
  EXPECT_EQ(f.header.time_cpu_cycles, 0x12345678U);
  EXPECT_EQ(f.header.num_detected_objects, 2U);
  EXPECT_EQ(f.header.num_tlvs, 3U);
  EXPECT_EQ(f.header.subframe_number, 0U);
  EXPECT_EQ(f.detections.receive_time, Time::from_ns(42));
  EXPECT_EQ(f.detections.frame_number, 7U);
  ASSERT_EQ(f.detections.detections.size(), 2U);
  const RadarDetection& a = f.detections.detections[0];
  const RadarDetection& b = f.detections.detections[1];
  EXPECT_EQ(a.position_m, Eigen::Vector3f(1.0F, 2.0F, -0.5F));
  EXPECT_EQ(a.doppler_m_s, 0.25F);
  EXPECT_FLOAT_EQ(a.snr_db, 12.3F);
  EXPECT_FLOAT_EQ(a.noise_db, -4.5F);
  EXPECT_EQ(b.position_m, Eigen::Vector3f(-1.5F, 4.0F, 0.0F));
  EXPECT_EQ(b.doppler_m_s, -1.0F);
  EXPECT_FLOAT_EQ(b.snr_db, 25.0F);
  EXPECT_FLOAT_EQ(b.noise_db, 5.0F);
  EXPECT_TRUE(f.has_side_info);
  EXPECT_EQ(f.range_profile, (std::vector<std::uint16_t>{512, 1024, 1, 65535}));
  EXPECT_TRUE(f.noise_profile.empty());
  EXPECT_FALSE(f.stats.has_value());
  EXPECT_EQ(f.unknown_tlvs, 0U);
}

TEST(TiMmwaveFrame, EncoderReproducesHandBuiltFrameByteForByte) {
  std::vector<std::byte> out;
  encode_ti_mmwave_frame(golden_content(), out);
  EXPECT_EQ(out, kGolden);
}

TEST(TiMmwaveFrame, SideInfoBeforePointsIsAppliedToThePoints) {
  // Move TLV 7 (bytes 96..111) in front of TLV 1 (bytes 40..79); lengths unchanged.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < 40; ++i) order.push_back(i);
  for (std::size_t i = 96; i < 112; ++i) order.push_back(i);
  for (std::size_t i = 40; i < 96; ++i) order.push_back(i);
  for (std::size_t i = 112; i < 128; ++i) order.push_back(i);
  std::vector<std::byte> f;
  for (std::size_t i : order) f.push_back(kGolden[i]);
  TiMmwaveFrame frame;
  ASSERT_EQ(decode_ti_mmwave_frame(f, Time(), frame), TiMmwaveFrameStatus::kOk);
  EXPECT_FLOAT_EQ(frame.detections.detections[1].snr_db, 25.0F);
}

TEST(TiMmwaveFrame, WithoutSideInfoSnrIsNaN) {
  auto c = golden_content();
  c.side_info = false;
  std::vector<std::byte> out;
  encode_ti_mmwave_frame(c, out);
  TiMmwaveFrame f;
  ASSERT_EQ(decode_ti_mmwave_frame(out, Time(), f), TiMmwaveFrameStatus::kOk);
  EXPECT_FALSE(f.has_side_info);
  EXPECT_TRUE(std::isnan(f.detections.detections[0].snr_db));
  PointCloud cloud;
  radar_detections_to_point_cloud(f.detections, "radar", cloud);
  EXPECT_EQ(cloud.intensities()[0], 0.0F);
}

TEST(TiMmwaveFrame, SkipsHeatMapsAndUnknownTlvsByLengthAndReportsThem) {
  auto c = golden_content();
  c.extra_tlvs.push_back({4, std::vector<std::byte>(256 * 12 * 4, std::byte{0x11})});
  c.extra_tlvs.push_back({5, std::vector<std::byte>(256 * 16 * 2, std::byte{0x22})});
  c.extra_tlvs.push_back({8, std::vector<std::byte>(64, std::byte{0x33})});
  c.extra_tlvs.push_back({0x1234, std::vector<std::byte>(13, std::byte{0x44})});
  c.noise_profile = {7, 8, 9};
  c.stats = TiMmwaveStats{1, 2, 3, 4, 5, 6};
  TiMmwaveTemperatureStats t;
  t.temp_report_valid = 0;
  t.time_ms = 1234;
  t.temperatures_c = {40, 41, 42, 43, 50, 51, 52, -5, 60, 61};
  c.temperature = t;
  std::vector<std::byte> out;
  encode_ti_mmwave_frame(c, out);
  EXPECT_EQ(out.size() % 32, 0U);
  TiMmwaveFrame f;
  ASSERT_EQ(decode_ti_mmwave_frame(out, Time(), f), TiMmwaveFrameStatus::kOk);
  EXPECT_EQ(f.azimuth_static_heat_map_bytes, 256U * 12 * 4);
  EXPECT_EQ(f.range_doppler_heat_map_bytes, 256U * 16 * 2);
  EXPECT_EQ(f.azimuth_elevation_heat_map_bytes, 64U);
  EXPECT_EQ(f.unknown_tlvs, 1U);
  EXPECT_EQ(f.noise_profile, (std::vector<std::uint16_t>{7, 8, 9}));
  ASSERT_TRUE(f.stats.has_value());
  EXPECT_EQ(f.stats->inter_frame_processing_time_us, 1U);
  EXPECT_EQ(f.stats->inter_frame_cpu_load_percent, 6U);
  ASSERT_TRUE(f.temperature.has_value());
  EXPECT_EQ(f.temperature->time_ms, 1234U);
  EXPECT_EQ(f.temperature->temperatures_c[7], -5);
  EXPECT_EQ(f.detections.detections.size(), 2U);
}

TEST(TiMmwaveFrame, RejectsEachMalformationWithItsReason) {
  TiMmwaveFrame f;
  auto expect = [&](std::vector<std::byte> b, TiMmwaveFrameStatus s) {
    EXPECT_EQ(decode_ti_mmwave_frame(b, Time(), f), s) << to_string(s);
  };
  auto g = kGolden;
  g[3] = std::byte{0x00};
  expect(g, TiMmwaveFrameStatus::kBadMagic);
  expect(std::vector<std::byte>(kGolden.begin(), kGolden.begin() + 39), TiMmwaveFrameStatus::kShortHeader);
  g = kGolden;
  set_u32(g, 12, 39);
  expect(g, TiMmwaveFrameStatus::kBadTotalLength);
  g = kGolden;
  set_u32(g, 12, 129);  // more than the bytes given
  expect(g, TiMmwaveFrameStatus::kBadTotalLength);
  g = kGolden;
  set_u32(g, 32, 33);
  expect(g, TiMmwaveFrameStatus::kTooManyTlvs);
  g = kGolden;
  set_u32(g, 28, 5000);
  expect(g, TiMmwaveFrameStatus::kTooManyDetections);
  g = kGolden;
  set_u32(g, 32, 6);  // TLV headers run into padding, then past the end
  expect(g, TiMmwaveFrameStatus::kTlvOverrun);
  g = kGolden;
  set_u32(g, 44, 200);  // TLV 1 length beyond the frame
  expect(g, TiMmwaveFrameStatus::kTlvOverrun);
  g = kGolden;
  set_u32(g, 28, 1);  // numDetectedObj disagrees with TLV 1 length
  expect(g, TiMmwaveFrameStatus::kBadTlvLength);
  g = kGolden;
  set_u32(g, 100, 4);  // TLV 7 shorter than numDetectedObj × 4
  expect(g, TiMmwaveFrameStatus::kBadTlvLength);
  g = kGolden;
  set_u32(g, 80, 7);  // TLV 2 relabelled as a second TLV 7 (length 8 fits)
  expect(g, TiMmwaveFrameStatus::kDuplicateTlv);
  g = kGolden;
  set_u32(g, 48, 0x7FC00000);  // x of point 0 = NaN
  expect(g, TiMmwaveFrameStatus::kNonFinitePoint);
  g = kGolden;
  set_u32(g, 40, 0x55);  // TLV 1 becomes unknown type 0x55: side info has no points
  expect(g, TiMmwaveFrameStatus::kSideInfoWithoutPoints);
}

}  // namespace
}  // namespace cairn::drivers
