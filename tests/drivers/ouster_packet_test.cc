// Packet layouts, headers and pixel fields of the Ouster profiles (protocols.md §2.2–2.3).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "cairn/drivers/ouster/ouster_packet_format.h"

namespace cairn::drivers {
namespace {

OusterPacketFormat make(OusterLidarProfile p, int h) {
  auto f = OusterPacketFormat::create(p, h, 16);
  EXPECT_TRUE(f.ok());
  return *f;
}

void put(std::vector<std::byte>& b, std::size_t off, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) b[off + i] = static_cast<std::byte>((v >> (8 * i)) & 0xFF);
}

TEST(OusterPacketFormat, PacketSizesMatchTheProtocolTable) {
  EXPECT_EQ(make(OusterLidarProfile::kLegacy, 32).packet_size(), 6464U);
  EXPECT_EQ(make(OusterLidarProfile::kLegacy, 64).packet_size(), 12608U);
  EXPECT_EQ(make(OusterLidarProfile::kLegacy, 128).packet_size(), 24896U);
  EXPECT_EQ(make(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 64).packet_size(), 12544U);
  EXPECT_EQ(make(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 128).packet_size(), 24832U);
  EXPECT_EQ(make(OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual, 128).packet_size(), 33024U);
  EXPECT_EQ(make(OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual, 32).packet_size(), 8448U);
  EXPECT_EQ(make(OusterLidarProfile::kRng15Rfl8Nir8, 128).packet_size(), 8448U);
  EXPECT_EQ(make(OusterLidarProfile::kFusaRng15Rfl8Nir8Dual, 128).packet_size(), 16640U);
}

TEST(OusterPacketFormat, RejectsUnknownProfileAndOversizedPackets) {
  EXPECT_FALSE(OusterPacketFormat::create(OusterLidarProfile::kUnknown, 64, 16).ok());
  EXPECT_FALSE(OusterPacketFormat::create(OusterLidarProfile::kFiveWordPixel, 1024, 16).ok());
  EXPECT_FALSE(OusterPacketFormat::create(OusterLidarProfile::kLegacy, 0, 16).ok());
}

TEST(OusterPacketFormat, DecodesTheWorkedSingleReturnPixel) {
  // protocols.md §2.3: 88 13 00 00 2A 00 34 12 10 00 00 00.
  const auto f = make(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 64);
  std::vector<std::byte> p(f.packet_size());
  const std::uint8_t px[12] = {0x88, 0x13, 0x00, 0x00, 0x2A, 0x00, 0x34, 0x12, 0x10, 0x00, 0x00, 0x00};
  const std::size_t off = f.pixel_offset(2, 7);
  std::memcpy(p.data() + off, px, 12);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kRange)), 5000U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kFlags)), 0U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kReflectivity)), 42U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kSignal)), 4660U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kNearIr)), 16U);
}

TEST(OusterPacketFormat, LowDataRateScalesRangeAndNearIr) {
  const auto f = make(OusterLidarProfile::kRng15Rfl8Nir8, 128);
  std::vector<std::byte> p(f.packet_size());
  const std::size_t off = f.pixel_offset(0, 0);
  put(p, off, 0x8000 | 625, 2);  // flag bit 15, range 625 × 8 mm
  put(p, off + 2, 77, 1);        // reflectivity
  put(p, off + 3, 3, 1);         // near-IR 3 × 16 photons
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kRange)), 5000U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kFlags)), 1U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kReflectivity)), 77U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kNearIr)), 48U);
}

TEST(OusterPacketFormat, DualReturnFieldsComeFromTheirOwnBytes) {
  const auto f = make(OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual, 32);
  std::vector<std::byte> p(f.packet_size());
  const std::size_t off = f.pixel_offset(15, 31);
  put(p, off, (0x1FULL << 19) | 123456, 3);  // range + 5 flag bits in byte 2
  put(p, off + 3, 200, 1);
  put(p, off + 4, (0x3ULL << 19) | 7000, 3);
  put(p, off + 7, 9, 1);
  put(p, off + 8, 1111, 2);
  put(p, off + 10, 2222, 2);
  put(p, off + 12, 3333, 2);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kRange)), 123456U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kFlags)), 0x1FU);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kReflectivity)), 200U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kRange2)), 7000U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kFlags2)), 3U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kReflectivity2)), 9U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kSignal)), 1111U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kSignal2)), 2222U);
  EXPECT_EQ(OusterPacketFormat::field_value(p, off, *f.layout(OusterField::kNearIr)), 3333U);
  EXPECT_EQ(off + 16, f.packet_size() - 32);  // last pixel ends at the footer
}

TEST(OusterPacketFormat, LegacyColumnHeaderAndStatusFooter) {
  const auto f = make(OusterLidarProfile::kLegacy, 64);
  std::vector<std::byte> p(f.packet_size());
  const std::size_t col = 5 * f.column_size();
  put(p, col, 123456789012ULL, 8);
  put(p, col + 8, 517, 2);
  put(p, col + 10, 4242, 2);
  put(p, col + 12, 45056, 4);
  put(p, col + f.column_size() - 4, 0xFFFFFFFFU, 4);
  put(p, 10, 4242, 2);  // column 0 frame id = the packet's frame id
  const auto c = f.column_header(p, 5);
  EXPECT_EQ(c.timestamp_ns, 123456789012ULL);
  EXPECT_EQ(c.measurement_id, 517);
  EXPECT_EQ(c.frame_id, 4242);
  EXPECT_EQ(c.encoder_count, 45056U);
  EXPECT_TRUE(c.valid());
  EXPECT_FALSE(f.column_header(p, 4).valid());
  auto h = f.parse_header(p);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->frame_id, 4242U);
}

TEST(OusterPacketFormat, ParsesStandardPacketHeaderIncludingShotLimitingAndThermalState) {
  const auto f = make(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 64);
  std::vector<std::byte> p(f.packet_size());
  put(p, 0, 1, 2);
  put(p, 2, 777, 2);
  put(p, 4, 0xABCDEF, 3);
  put(p, 7, 122201000998ULL, 5);
  put(p, 16, 9, 1);
  put(p, 17, 4, 1);
  put(p, 18, 0xF1, 1);
  put(p, 19, 0xE2, 1);
  auto h = f.parse_header(p);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(h->frame_id, 777U);
  EXPECT_EQ(h->init_id, 0xABCDEFU);
  EXPECT_EQ(h->serial_number, 122201000998ULL);
  EXPECT_EQ(h->countdown_thermal_shutdown, 9);
  EXPECT_EQ(h->countdown_shot_limiting, 4);
  EXPECT_EQ(h->thermal_shutdown, 1);
  EXPECT_EQ(h->shot_limiting, 2);
}

TEST(OusterPacketFormat, RejectsWrongSizeAndWrongPacketType) {
  const auto f = make(OusterLidarProfile::kRng19Rfl8Sig16Nir16, 64);
  std::vector<std::byte> p(f.packet_size());
  put(p, 0, 2, 2);  // IMU type
  auto wrong_type = f.parse_header(p);
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.error().message.find("packet type 2"), std::string::npos);
  p.resize(p.size() - 1);
  auto short_packet = f.parse_header(p);
  ASSERT_FALSE(short_packet.ok());
  EXPECT_NE(short_packet.error().message.find("expected 12544"), std::string::npos) << short_packet.error().message;
}

TEST(OusterPacketFormat, DefaultScanFieldsExcludeFlagsAndRawWords) {
  const auto f = make(OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual, 32);
  const std::vector<OusterField> expected = {OusterField::kRange, OusterField::kRange2, OusterField::kSignal,
                                             OusterField::kSignal2, OusterField::kReflectivity,
                                             OusterField::kReflectivity2, OusterField::kNearIr};
  EXPECT_EQ(f.default_scan_fields(), expected);
  EXPECT_EQ(ouster_scan_field_width_bytes(OusterField::kRange), 4U);
  EXPECT_EQ(ouster_scan_field_width_bytes(OusterField::kNearIr), 2U);
  EXPECT_EQ(ouster_scan_field_width_bytes(OusterField::kReflectivity), 1U);
}

}  // namespace
}  // namespace cairn::drivers
