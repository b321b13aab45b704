#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"

#include <algorithm>
#include <cmath>

#include "cairn/drivers/velodyne/velodyne_packet_layout.h"
#include "le_bytes.h"

namespace cairn::drivers {

namespace L = velodyne_layout;
using velodyne_detail::write_u16le;
using velodyne_detail::write_u32le;
using velodyne_detail::write_u8;

std::uint16_t Vlp16PacketEncoder::distance_units(float range_m) {
  if (!(range_m > 0.0F)) return 0;
  const double units = std::round(static_cast<double>(range_m) / kDistanceResolutionM);
  if (units >= 65536.0) return 0;
  return static_cast<std::uint16_t>(units);
}

void Vlp16PacketEncoder::encode(const Vlp16PacketContents& contents, std::span<std::byte, 1206> out) {
  const std::span<std::byte> bytes(out.data(), out.size());
  for (std::size_t b = 0; b < L::kBlocks; ++b) {
    write_u16le(bytes, L::block_offset(b) + L::kBlockFlagOffset, L::kUpperBlockFlag);
    write_u16le(bytes, L::block_offset(b) + L::kBlockAzimuthOffset,
                static_cast<std::uint16_t>(contents.block_azimuth_centideg[b] % L::kAzimuthUnits));
    for (std::size_t k = 0; k < L::kSlotsPerBlock; ++k) {
      const Vlp16Firing& firing = contents.firings[2 * b + k / 16];
      const std::size_t laser = k % 16;
      write_u16le(bytes, L::slot_offset(b, k), distance_units(firing.range_m[laser]));
      write_u8(bytes, L::slot_offset(b, k) + 2, firing.intensity[laser]);
    }
  }
  write_u32le(bytes, L::kTimestampOffset, contents.timestamp_us_past_hour % L::kMicrosecondsPerHour);
  write_u8(bytes, L::kReturnModeOffset, contents.return_mode);
  write_u8(bytes, L::kProductIdOffset, contents.product_id);
}

void Vlp16PacketEncoder::encode_position(std::uint32_t timestamp_us_past_hour, VelodynePpsStatus pps,
                                         std::string_view nmea, std::span<std::byte, 512> out) {
  std::fill(out.begin(), out.end(), std::byte{0});
  const std::span<std::byte> bytes(out.data(), out.size());
  write_u32le(bytes, 198, timestamp_us_past_hour % L::kMicrosecondsPerHour);
  write_u8(bytes, 202, static_cast<std::uint8_t>(pps));
  const std::size_t n = std::min<std::size_t>(nmea.size(), 127);
  for (std::size_t i = 0; i < n; ++i) write_u8(bytes, 206 + i, static_cast<std::uint8_t>(nmea[i]));
}

}  // namespace cairn::drivers
