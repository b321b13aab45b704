// VelodynePacketDecoder, position packet and time reconstruction: golden worked examples of
// protocols.md §1.5–1.8, dual-return classification, and rejection of malformed packets.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"
#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"

namespace cairn::drivers {
namespace {

using Packet = std::array<std::byte, 1206>;

void put16(Packet& p, std::size_t o, unsigned v) {
  p[o] = static_cast<std::byte>(v & 0xFF);
  p[o + 1] = static_cast<std::byte>((v >> 8) & 0xFF);
}

// Single-strongest VLP-16 packet, block azimuths 28979 + 40·(b − 5) (the §1.6 example).
Packet example_packet() {
  Vlp16PacketContents c;
  for (std::size_t b = 0; b < 12; ++b) c.block_azimuth_centideg[b] = static_cast<std::uint16_t>(28979 + 40 * (static_cast<int>(b) - 5));
  c.timestamp_us_past_hour = 761170844;
  Packet p{};
  Vlp16PacketEncoder::encode(c, p);
  return p;
}

TEST(VelodyneDecoder, SlotTimeOffsetsFollowProtocolTables) {
  const VelodyneFiringTiming vlp16 = VelodyneCalibration::builtin(VelodyneModel::kVlp16).timing();
  EXPECT_EQ(velodyne_slot_time_offset_ns(vlp16, false, 5, 23), 624384);  // §1.5 worked example
  EXPECT_EQ(velodyne_slot_time_offset_ns(vlp16, false, 0, 0), 0);
  EXPECT_EQ(velodyne_slot_time_offset_ns(vlp16, true, 5, 23), 55296 * 5 + 2304 * 7);  // 55.296·(2·2+1)+2.304·7
  const VelodyneFiringTiming vlp32 = VelodyneCalibration::builtin(VelodyneModel::kVlp32c).timing();
  EXPECT_EQ(velodyne_slot_time_offset_ns(vlp32, false, 3, 7), 55296 * 3 + 2304 * 3);
  const VelodyneFiringTiming hdl32 = VelodyneCalibration::builtin(VelodyneModel::kHdl32e).timing();
  EXPECT_EQ(velodyne_slot_time_offset_ns(hdl32, false, 3, 7), 46080 * 3 + 1152 * 7);
}

TEST(VelodyneDecoder, ReproducesWorkedExamplesOfSections15To17) {
  Packet p = example_packet();
  // §1.7: laser 0 in block 5, distance bytes 07 0C.
  p[5 * 100 + 4] = std::byte{0x07};
  p[5 * 100 + 5] = std::byte{0x0C};
  p[5 * 100 + 6] = std::byte{77};
  // §1.5/§1.6: block 5, slot 23 (sequence 1, laser 7).
  put16(p, 5 * 100 + 4 + 3 * 23, 1000);
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> pts;
  auto info = decoder.decode(p, VelodyneReturnSelection::kAll, pts);
  ASSERT_TRUE(info.ok()) << info.error().message;
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_EQ(info->points_emitted, 2U);
  EXPECT_EQ(info->points_zero_range, 382U);
  EXPECT_EQ(info->timestamp_us_past_hour, 761170844U);

  const VelodynePoint& a = pts[0];
  EXPECT_EQ(a.laser_id, 0);
  EXPECT_EQ(a.ring, 0);
  EXPECT_FLOAT_EQ(a.distance_m, 6.158F);
  EXPECT_NEAR(a.azimuth_deg, 289.79, 1e-4);
  EXPECT_EQ(a.intensity, 77.0F);
  EXPECT_EQ(a.time_offset_ns, 5 * 110592);
  // ROS frame (2.014, 5.597, −1.583); the velodyne_pointcloud offset model differs by < 4 mm (§1.7).
  EXPECT_NEAR(a.x, 2.014, 0.004);
  EXPECT_NEAR(a.y, 5.597, 0.004);
  EXPECT_NEAR(a.z, -1.583, 0.001);

  const VelodynePoint& b = pts[1];
  EXPECT_EQ(b.laser_id, 7);
  EXPECT_EQ(b.ring, 11);
  EXPECT_EQ(b.time_offset_ns, 624384);
  EXPECT_NEAR(b.azimuth_deg, 290.0483, 1e-3);  // §1.6: 29004.83 → 290.048°
  EXPECT_EQ(b.return_type, static_cast<std::uint8_t>(VelodyneReturnType::kStrongest));
}

TEST(VelodyneDecoder, SimpleFormulaWithoutOffsetsMatchesSection17) {
  VelodyneCalibration cal = VelodyneCalibration::builtin(VelodyneModel::kVlp16);
  for (auto& l : cal.lasers) l.vertical_offset_m = 0;
  Packet p = example_packet();
  p[5 * 100 + 4] = std::byte{0x07};
  p[5 * 100 + 5] = std::byte{0x0C};
  std::vector<VelodynePoint> pts;
  ASSERT_TRUE(VelodynePacketDecoder(cal).decode(p, VelodyneReturnSelection::kAll, pts).ok());
  ASSERT_EQ(pts.size(), 1U);
  EXPECT_NEAR(pts[0].x, 2.014, 5e-4);   // Velodyne y
  EXPECT_NEAR(pts[0].y, 5.597, 5e-4);   // −Velodyne x
  EXPECT_NEAR(pts[0].z, -1.594, 5e-4);  // R sin ω, without the +11.2 mm offset
}

TEST(VelodyneDecoder, ReconstructsTopOfHourTimestampOfSection18) {
  Packet p = example_packet();
  p[1200] = std::byte{0x9C};
  p[1201] = std::byte{0x8B};
  p[1202] = std::byte{0x5E};
  p[1203] = std::byte{0x2D};
  std::vector<VelodynePoint> pts;
  auto info = VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16)).decode(p, VelodyneReturnSelection::kAll, pts);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->timestamp_us_past_hour, 761170844U);  // 12 min 41.170844 s
  const std::int64_t hour = 3600LL * 1'000'000'000LL;
  const Time day = Time::from_ns(473'000LL * hour);
  EXPECT_EQ(velodyne_time_from_top_of_hour(761170844U, day + Duration::seconds(13 * 60.0)).ns(),
            (day + Duration::microseconds(761170844)).ns());
  // Host just past the hour, packet from the end of the previous hour.
  EXPECT_EQ(velodyne_time_from_top_of_hour(3'599'900'000U, day + Duration::seconds(3600 + 10.0)).ns(),
            (day + Duration::microseconds(3'599'900'000LL)).ns());
  // Host just before the hour, packet from the start of the next hour.
  EXPECT_EQ(velodyne_time_from_top_of_hour(100'000U, day + Duration::seconds(3599.0)).ns(),
            (day + Duration::seconds(3600.1)).ns());
}

TEST(VelodyneTimeReconstructor, UnwrapsFreeRunningCounterMonotonically) {
  VelodyneTimeReconstructor clock(VelodyneTimeReconstructor::Mode::kMonotonicUnwrap);
  const Time host = Time::from_seconds(1000.0);
  const Time t0 = clock.reconstruct(3'599'990'000U, host);
  EXPECT_EQ(t0, host);
  const Time t1 = clock.reconstruct(10'000U, host + Duration::milliseconds(20));
  EXPECT_EQ((t1 - t0).ns(), 20'000'000);
  EXPECT_EQ(clock.hour_wraps(), 1);
  const Time late = clock.reconstruct(3'599'995'000U, host);  // reordered packet from before the wrap
  EXPECT_EQ((late - t0).ns(), 5'000'000);
  const Time t2 = clock.reconstruct(20'000U, host);
  EXPECT_EQ((t2 - t0).ns(), 30'000'000);
  EXPECT_EQ(clock.hour_wraps(), 1);
}

TEST(VelodyneDecoder, RejectsWrongSizeNamingExpectedLength) {
  const Packet p = example_packet();
  std::vector<VelodynePoint> pts;
  auto r = VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16))
               .decode(std::span<const std::byte>(p.data(), 1205), VelodyneReturnSelection::kAll, pts);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("1206"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("1205"), std::string::npos) << r.error().message;
  EXPECT_TRUE(pts.empty());
}

TEST(VelodyneDecoder, RejectsBadBlockFlagNamingByteOffset) {
  Packet p = example_packet();
  put16(p, 300, 0xDDFF);
  std::vector<VelodynePoint> pts;
  auto r = VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16)).decode(p, VelodyneReturnSelection::kAll, pts);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("byte offset 300"), std::string::npos) << r.error().message;
  EXPECT_TRUE(pts.empty());
  Packet q = example_packet();
  put16(q, 702, 36001);
  auto r2 = VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16)).decode(q, VelodyneReturnSelection::kAll, pts);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("byte offset 702"), std::string::npos) << r2.error().message;
}

TEST(VelodyneDecoder, ClassifiesDualReturnPairs) {
  Packet p = example_packet();
  p[1204] = std::byte{0x39};
  for (std::size_t b = 0; b < 12; b += 2) put16(p, b * 100 + 2 + 100, 28979 + 80 * (static_cast<int>(b / 2) - 2));
  for (std::size_t b = 0; b < 12; b += 2) put16(p, b * 100 + 2, 28979 + 80 * (static_cast<int>(b / 2) - 2));
  auto slot = [&](std::size_t b, std::size_t k, unsigned raw, unsigned intensity) {
    put16(p, b * 100 + 4 + 3 * k, raw);
    p[b * 100 + 6 + 3 * k] = static_cast<std::byte>(intensity);
  };
  slot(0, 0, 1000, 50);  // last, dimmer
  slot(1, 0, 1200, 80);  // strongest
  slot(0, 1, 1500, 60);  // identical pair → one point
  slot(1, 1, 1500, 60);
  slot(2, 2, 2000, 90);  // last is also the strongest
  slot(3, 2, 1800, 30);  // → second strongest
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> all;
  ASSERT_TRUE(decoder.decode(p, VelodyneReturnSelection::kAll, all).ok());
  ASSERT_EQ(all.size(), 5U);
  auto type = [](const VelodynePoint& q) { return static_cast<VelodyneReturnType>(q.return_type); };
  EXPECT_EQ(type(all[0]), VelodyneReturnType::kLast);
  EXPECT_EQ(type(all[1]), VelodyneReturnType::kBoth);
  EXPECT_EQ(type(all[2]), VelodyneReturnType::kStrongest);
  EXPECT_EQ(all[2].time_offset_ns, all[0].time_offset_ns);  // both blocks of a pair fire together
  EXPECT_FLOAT_EQ(all[2].azimuth_deg, all[0].azimuth_deg);
  EXPECT_EQ(type(all[3]), VelodyneReturnType::kBoth);
  EXPECT_EQ(type(all[4]), VelodyneReturnType::kSecondStrongest);
  EXPECT_EQ(all[3].time_offset_ns, 110592 + 2 * 2304);

  std::vector<VelodynePoint> strongest;
  ASSERT_TRUE(decoder.decode(p, VelodyneReturnSelection::kStrongest, strongest).ok());
  ASSERT_EQ(strongest.size(), 3U);  // one per firing
  EXPECT_FLOAT_EQ(strongest[0].distance_m, 3.0F);  // block order: identical pair first
  EXPECT_FLOAT_EQ(strongest[1].distance_m, 2.4F);
  EXPECT_FLOAT_EQ(strongest[2].distance_m, 4.0F);
  std::vector<VelodynePoint> last;
  ASSERT_TRUE(decoder.decode(p, VelodyneReturnSelection::kLast, last).ok());
  ASSERT_EQ(last.size(), 3U);
  EXPECT_FLOAT_EQ(last[0].distance_m, 2.0F);
}

TEST(VelodyneDecoder, DropsRangesOutsideConfiguredLimitsAndCountsThem) {
  Packet p = example_packet();
  put16(p, 4, 100);     // 0.2 m
  put16(p, 7, 10000);   // 20 m
  VelodyneDecoderOptions o;
  o.min_range_m = 0.3;
  o.max_range_m = 10.0;
  std::vector<VelodynePoint> pts;
  auto info = VelodynePacketDecoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16), o).decode(p, VelodyneReturnSelection::kAll, pts);
  ASSERT_TRUE(info.ok());
  EXPECT_TRUE(pts.empty());
  EXPECT_EQ(info->points_out_of_range, 2U);
}

TEST(VelodynePositionPacket, DecodesTimestampPpsAndNmeaChecksum) {
  std::array<std::byte, 512> p{};
  const std::string rmc = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
  Vlp16PacketEncoder::encode_position(761170844U, VelodynePpsStatus::kLocked, rmc + "\r\n", p);
  auto r = decode_velodyne_position_packet(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->timestamp_us_past_hour, 761170844U);
  EXPECT_EQ(r->pps_status, VelodynePpsStatus::kLocked);
  EXPECT_EQ(r->nmea, rmc);
  EXPECT_TRUE(r->nmea_present);
  EXPECT_TRUE(r->nmea_checksum_ok);
  EXPECT_FALSE(nmea_checksum_ok("$GPRMC,123519,A*00"));
  EXPECT_FALSE(decode_velodyne_position_packet(std::span<const std::byte>(p.data(), 511)).ok());
}

}  // namespace
}  // namespace cairn::drivers
