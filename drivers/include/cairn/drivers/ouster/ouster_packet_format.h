#pragma once
// Ouster lidar packet layouts as data (protocols.md §2.2–2.3; field tables as in ouster-sdk's
// parsing.cpp, checked against the SDK's own digests of real captures):
//  LEGACY: no packet header/footer; column = 16-byte header (timestamp u64 @0, measurement id u16 @8,
//    frame id u16 @10, encoder u32 @12), H pixels, u32 status footer.
//  Every other profile: 32-byte packet header, columns with a 12-byte header (timestamp u64 @0,
//    measurement id u16 @8, status u16 @10), no column footer, 32-byte packet footer.
//  FUSA_RNG15_RFL8_NIR8_DUAL uses the FuSa packet header (u8 type @0, init id 24 bit @1, frame id
//    u32 @4, serial 40 bit @11).
// A pixel field value = (LE read of width_bytes at pixel + offset) & mask (0 = none), then shifted
// right by shift (> 0) or left by −shift (< 0). All fields fit in 32 bits.
// Pure and const: safe to share between threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/drivers/ouster/ouster_metadata.h"

namespace cairn::drivers {

// Channel fields in ouster-sdk's ChanField order (the digest files list them in this order).
enum class OusterField : std::uint8_t {
  kRange = 0,
  kRange2,
  kSignal,
  kSignal2,
  kReflectivity,
  kReflectivity2,
  kNearIr,
  kFlags,
  kFlags2,
  kRaw32Word1,
  kRaw32Word2,
  kRaw32Word3,
  kRaw32Word4,
  kRaw32Word5,
};
inline constexpr std::size_t kOusterFieldCount = 14;

// "RANGE", "NEAR_IR", "RAW32_WORD1", ...
const char* to_string(OusterField field);
// Element size of the field in a decoded scan (the SDK's LidarScan dtype): RANGE* u32, SIGNAL* u16,
// REFLECTIVITY* u8, NEAR_IR u16, FLAGS* u8, RAW32_* u32.
std::size_t ouster_scan_field_width_bytes(OusterField field);

struct OusterFieldLayout {
  OusterField field;
  std::uint8_t width_bytes;  // 1, 2 or 4: how many bytes are read (and the packet-level dtype)
  std::uint8_t offset;       // within the pixel
  std::uint32_t mask;        // applied after the read; 0 = no mask
  std::int8_t shift;         // > 0: right shift, < 0: left shift
};

struct OusterPacketHeader {
  std::uint16_t packet_type = 0;  // 1 = lidar (0 for LEGACY, which has no header)
  std::uint32_t frame_id = 0;     // LEGACY: frame id of column 0
  std::uint32_t init_id = 0;      // 24 bit; 0 for LEGACY
  std::uint64_t serial_number = 0;  // 40 bit; 0 for LEGACY
  std::uint8_t alert_flags = 0;
  std::uint8_t countdown_thermal_shutdown = 0;
  std::uint8_t countdown_shot_limiting = 0;
  std::uint8_t thermal_shutdown = 0;  // low nibble; 0 = normal
  std::uint8_t shot_limiting = 0;     // low nibble; 0 = normal
};

struct OusterColumnHeader {
  std::uint64_t timestamp_ns = 0;
  std::uint16_t measurement_id = 0;
  std::uint32_t status = 0;         // LEGACY: the u32 footer (0xFFFFFFFF valid); else the u16 status
  std::uint32_t encoder_count = 0;  // LEGACY only, else 0
  std::uint16_t frame_id = 0;       // LEGACY only (per column), else 0
  bool valid() const { return (status & 1U) != 0; }
};

class OusterPacketFormat {
 public:
  // Error for kUnknown profiles, sizes outside 1..1024 rows / 1..256 columns, or packets > 65535 B.
  static Result<OusterPacketFormat> create(OusterLidarProfile profile, int pixels_per_column, int columns_per_packet);
  static Result<OusterPacketFormat> from_metadata(const OusterMetadata& metadata);

  OusterLidarProfile profile() const { return profile_; }
  bool legacy() const { return profile_ == OusterLidarProfile::kLegacy; }
  int pixels_per_column() const { return pixels_per_column_; }
  int columns_per_packet() const { return columns_per_packet_; }
  std::size_t packet_size() const { return packet_size_; }
  std::size_t packet_header_size() const { return packet_header_size_; }
  std::size_t column_header_size() const { return column_header_size_; }
  std::size_t column_size() const { return column_size_; }
  std::size_t pixel_size() const { return pixel_size_; }

  // Every field the profile carries, in OusterField order.
  std::span<const OusterFieldLayout> fields() const { return fields_; }
  const OusterFieldLayout* layout(OusterField field) const;
  // The fields an SDK LidarScan holds by default (RANGE*, SIGNAL*, REFLECTIVITY*, NEAR_IR).
  std::vector<OusterField> default_scan_fields() const;

  // Size check (exactly packet_size()) and, for non-LEGACY, packet type 1. Error names the reason.
  Result<OusterPacketHeader> parse_header(std::span<const std::byte> packet) const;
  // Column c (0 ≤ c < columns_per_packet) of a packet whose size was checked.
  OusterColumnHeader column_header(std::span<const std::byte> packet, int column) const;
  // Offset of pixel (column, row) within the packet.
  std::size_t pixel_offset(int column, int row) const {
    return packet_header_size_ + static_cast<std::size_t>(column) * column_size_ + column_header_size_ +
           static_cast<std::size_t>(row) * pixel_size_;
  }
  // One field of the pixel starting at `pixel_offset` (bounds assumed checked).
  static std::uint32_t field_value(std::span<const std::byte> packet, std::size_t pixel_offset,
                                   const OusterFieldLayout& layout);

 private:
  OusterPacketFormat() = default;

  OusterLidarProfile profile_ = OusterLidarProfile::kUnknown;
  int pixels_per_column_ = 0;
  int columns_per_packet_ = 0;
  std::size_t packet_header_size_ = 0;
  std::size_t column_header_size_ = 0;
  std::size_t column_footer_size_ = 0;
  std::size_t packet_footer_size_ = 0;
  std::size_t pixel_size_ = 0;
  std::size_t column_size_ = 0;
  std::size_t packet_size_ = 0;
  std::vector<OusterFieldLayout> fields_;
};

}  // namespace cairn::drivers
