#include "cairn/drivers/ouster/ouster_packet_format.h"

#include <algorithm>
#include <string>

#include "ouster_le_bytes.h"

namespace cairn::drivers {
namespace {

using ouster_detail::read_le;
using ouster_detail::read_u16;
using ouster_detail::read_u32;
using ouster_detail::read_u64;
using ouster_detail::read_u8;
using F = OusterField;

// Tables: field, bytes read, offset in pixel, mask, shift (see the header for the semantics).
// LEGACY REFLECTIVITY is read as one byte: the SDK digests of the LEGACY captures hash a u8 array.
constexpr OusterFieldLayout kLegacy[] = {
    {F::kRange, 4, 0, 0x000fffff, 0},  {F::kSignal, 2, 6, 0, 0},      {F::kReflectivity, 1, 4, 0, 0},
    {F::kNearIr, 2, 8, 0, 0},          {F::kFlags, 1, 3, 0, 4},       {F::kRaw32Word1, 4, 0, 0, 0},
    {F::kRaw32Word2, 4, 4, 0, 0},      {F::kRaw32Word3, 4, 8, 0, 0},
};
constexpr OusterFieldLayout kSingle[] = {
    {F::kRange, 4, 0, 0x0007ffff, 0},  {F::kSignal, 2, 6, 0, 0},      {F::kReflectivity, 1, 4, 0, 0},
    {F::kNearIr, 2, 8, 0, 0},          {F::kFlags, 1, 2, 0xf8, 3},    {F::kRaw32Word1, 4, 0, 0, 0},
    {F::kRaw32Word2, 4, 4, 0, 0},      {F::kRaw32Word3, 4, 8, 0, 0},
};
constexpr OusterFieldLayout kDual[] = {
    {F::kRange, 4, 0, 0x0007ffff, 0},  {F::kRange2, 4, 4, 0x0007ffff, 0}, {F::kSignal, 2, 8, 0, 0},
    {F::kSignal2, 2, 10, 0, 0},        {F::kReflectivity, 1, 3, 0, 0},    {F::kReflectivity2, 1, 7, 0, 0},
    {F::kNearIr, 2, 12, 0, 0},         {F::kFlags, 1, 2, 0xf8, 3},        {F::kFlags2, 1, 6, 0xf8, 3},
    {F::kRaw32Word1, 4, 0, 0, 0},      {F::kRaw32Word2, 4, 4, 0, 0},      {F::kRaw32Word3, 4, 8, 0, 0},
    {F::kRaw32Word4, 4, 12, 0, 0},
};
// Low data rate: range in 8 mm units (<< 3), near-IR byte 3 in units of 16 photons.
constexpr OusterFieldLayout kLowDataRate[] = {
    {F::kRange, 4, 0, 0x7fff, -3},  {F::kReflectivity, 1, 2, 0, 0}, {F::kNearIr, 2, 2, 0xff00, 4},
    {F::kFlags, 1, 1, 0x80, 7},     {F::kRaw32Word1, 4, 0, 0, 0},
};
constexpr OusterFieldLayout kFiveWord[] = {
    {F::kRange, 4, 0, 0x0007ffff, 0},  {F::kRange2, 4, 4, 0x0007ffff, 0}, {F::kSignal, 2, 8, 0, 0},
    {F::kSignal2, 2, 10, 0, 0},        {F::kReflectivity, 1, 3, 0, 0},    {F::kReflectivity2, 1, 7, 0, 0},
    {F::kNearIr, 2, 12, 0, 0},         {F::kFlags, 1, 2, 0xf8, 3},        {F::kFlags2, 1, 6, 0xf8, 3},
    {F::kRaw32Word1, 4, 0, 0, 0},      {F::kRaw32Word2, 4, 4, 0, 0},      {F::kRaw32Word3, 4, 8, 0, 0},
    {F::kRaw32Word4, 4, 12, 0, 0},     {F::kRaw32Word5, 4, 16, 0, 0},
};
constexpr OusterFieldLayout kFusaDual[] = {
    {F::kRange, 4, 0, 0x7fff, -3},     {F::kRange2, 4, 4, 0x7fff, -3},    {F::kReflectivity, 1, 2, 0xff, 0},
    {F::kReflectivity2, 1, 6, 0xff, 0}, {F::kNearIr, 2, 3, 0xff, -4},     {F::kFlags, 1, 1, 0x80, 7},
    {F::kFlags2, 1, 5, 0x80, 7},       {F::kRaw32Word1, 4, 0, 0, 0},      {F::kRaw32Word2, 4, 4, 0, 0},
};

}  // namespace

const char* to_string(OusterField field) {
  switch (field) {
    case F::kRange: return "RANGE";
    case F::kRange2: return "RANGE2";
    case F::kSignal: return "SIGNAL";
    case F::kSignal2: return "SIGNAL2";
    case F::kReflectivity: return "REFLECTIVITY";
    case F::kReflectivity2: return "REFLECTIVITY2";
    case F::kNearIr: return "NEAR_IR";
    case F::kFlags: return "FLAGS";
    case F::kFlags2: return "FLAGS2";
    case F::kRaw32Word1: return "RAW32_WORD1";
    case F::kRaw32Word2: return "RAW32_WORD2";
    case F::kRaw32Word3: return "RAW32_WORD3";
    case F::kRaw32Word4: return "RAW32_WORD4";
    case F::kRaw32Word5: return "RAW32_WORD5";
  }
  return "UNKNOWN";
}

std::size_t ouster_scan_field_width_bytes(OusterField field) {
  switch (field) {
    case F::kSignal:
    case F::kSignal2:
    case F::kNearIr: return 2;
    case F::kReflectivity:
    case F::kReflectivity2:
    case F::kFlags:
    case F::kFlags2: return 1;
    default: return 4;
  }
}

Result<OusterPacketFormat> OusterPacketFormat::create(OusterLidarProfile profile, int pixels_per_column,
                                                      int columns_per_packet) {
  if (pixels_per_column < 1 || pixels_per_column > 1024) {
    return Error{"ouster packet format: pixels_per_column " + std::to_string(pixels_per_column) + " outside 1..1024"};
  }
  if (columns_per_packet < 1 || columns_per_packet > 256) {
    return Error{"ouster packet format: columns_per_packet " + std::to_string(columns_per_packet) + " outside 1..256"};
  }
  OusterPacketFormat f;
  f.profile_ = profile;
  f.pixels_per_column_ = pixels_per_column;
  f.columns_per_packet_ = columns_per_packet;
  std::span<const OusterFieldLayout> table;
  switch (profile) {
    case OusterLidarProfile::kLegacy: table = kLegacy; f.pixel_size_ = 12; break;
    case OusterLidarProfile::kRng19Rfl8Sig16Nir16: table = kSingle; f.pixel_size_ = 12; break;
    case OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual: table = kDual; f.pixel_size_ = 16; break;
    case OusterLidarProfile::kRng15Rfl8Nir8: table = kLowDataRate; f.pixel_size_ = 4; break;
    case OusterLidarProfile::kFiveWordPixel: table = kFiveWord; f.pixel_size_ = 20; break;
    case OusterLidarProfile::kFusaRng15Rfl8Nir8Dual: table = kFusaDual; f.pixel_size_ = 8; break;
    case OusterLidarProfile::kUnknown: return Error{"ouster packet format: unsupported udp_profile_lidar"};
  }
  const bool legacy = profile == OusterLidarProfile::kLegacy;
  f.packet_header_size_ = legacy ? 0 : 32;
  f.column_header_size_ = legacy ? 16 : 12;
  f.column_footer_size_ = legacy ? 4 : 0;
  f.packet_footer_size_ = legacy ? 0 : 32;
  f.column_size_ = f.column_header_size_ + static_cast<std::size_t>(pixels_per_column) * f.pixel_size_ + f.column_footer_size_;
  f.packet_size_ = f.packet_header_size_ + static_cast<std::size_t>(columns_per_packet) * f.column_size_ + f.packet_footer_size_;
  if (f.packet_size_ > 65535) {
    return Error{"ouster packet format: packet size " + std::to_string(f.packet_size_) + " exceeds 65535 bytes"};
  }
  f.fields_.assign(table.begin(), table.end());
  std::sort(f.fields_.begin(), f.fields_.end(),
            [](const OusterFieldLayout& a, const OusterFieldLayout& b) { return a.field < b.field; });
  return f;
}

Result<OusterPacketFormat> OusterPacketFormat::from_metadata(const OusterMetadata& metadata) {
  if (metadata.udp_profile_lidar == OusterLidarProfile::kUnknown) {
    return Error{"ouster packet format: unsupported udp_profile_lidar \"" + metadata.udp_profile_lidar_name + "\""};
  }
  return create(metadata.udp_profile_lidar, metadata.pixels_per_column, metadata.columns_per_packet);
}

const OusterFieldLayout* OusterPacketFormat::layout(OusterField field) const {
  for (const auto& l : fields_) {
    if (l.field == field) return &l;
  }
  return nullptr;
}

std::vector<OusterField> OusterPacketFormat::default_scan_fields() const {
  std::vector<OusterField> out;
  for (const auto& l : fields_) {
    if (l.field <= F::kNearIr) out.push_back(l.field);
  }
  return out;
}

Result<OusterPacketHeader> OusterPacketFormat::parse_header(std::span<const std::byte> packet) const {
  if (packet.size() != packet_size_) {
    return Error{"ouster lidar packet: " + std::to_string(packet.size()) + " bytes, expected " +
                 std::to_string(packet_size_) + " for " + to_string(profile_) + " with " +
                 std::to_string(pixels_per_column_) + " pixels per column"};
  }
  OusterPacketHeader h;
  if (legacy()) {
    h.frame_id = read_u16(packet, 10);
    return h;
  }
  if (profile_ == OusterLidarProfile::kFusaRng15Rfl8Nir8Dual) {
    h.packet_type = read_u8(packet, 0);
    h.init_id = static_cast<std::uint32_t>(read_le(packet, 1, 3));
    h.frame_id = read_u32(packet, 4);
    h.serial_number = read_le(packet, 11, 5);
  } else {
    h.packet_type = read_u16(packet, 0);
    h.frame_id = read_u16(packet, 2);
    h.init_id = static_cast<std::uint32_t>(read_le(packet, 4, 3));
    h.serial_number = read_le(packet, 7, 5);
    h.alert_flags = read_u8(packet, 12);
  }
  h.countdown_thermal_shutdown = read_u8(packet, 16);
  h.countdown_shot_limiting = read_u8(packet, 17);
  h.thermal_shutdown = read_u8(packet, 18) & 0x0FU;
  h.shot_limiting = read_u8(packet, 19) & 0x0FU;
  if (h.packet_type != 1) {
    return Error{"ouster lidar packet: packet type " + std::to_string(h.packet_type) + ", expected 1 (lidar)"};
  }
  return h;
}

OusterColumnHeader OusterPacketFormat::column_header(std::span<const std::byte> packet, int column) const {
  const std::size_t base = packet_header_size_ + static_cast<std::size_t>(column) * column_size_;
  OusterColumnHeader c;
  c.timestamp_ns = read_u64(packet, base);
  c.measurement_id = read_u16(packet, base + 8);
  if (legacy()) {
    c.frame_id = read_u16(packet, base + 10);
    c.encoder_count = read_u32(packet, base + 12);
    c.status = read_u32(packet, base + column_size_ - 4);
  } else {
    c.status = read_u16(packet, base + 10);
  }
  return c;
}

std::uint32_t OusterPacketFormat::field_value(std::span<const std::byte> packet, std::size_t pixel_offset,
                                              const OusterFieldLayout& layout) {
  auto v = static_cast<std::uint32_t>(read_le(packet, pixel_offset + layout.offset, layout.width_bytes));
  if (layout.mask != 0) v &= layout.mask;
  if (layout.shift > 0) v >>= layout.shift;
  if (layout.shift < 0) v <<= -layout.shift;
  return v;
}

}  // namespace cairn::drivers
