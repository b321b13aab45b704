#pragma once
// Inverse of VelodynePacketDecoder for the VLP-16 in single-strongest mode: builds bit-exact
// 1206-byte data packets (protocols.md §1.2) and 512-byte position packets (§1.9). Pure.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "cairn/drivers/velodyne/velodyne_position_packet.h"

namespace cairn::drivers {

// One firing sequence: 16 lasers in laser-id order.
struct Vlp16Firing {
  std::array<float, 16> range_m{};        // <= 0 or beyond 131.07 m → no return (distance 0)
  std::array<std::uint8_t, 16> intensity{};
};

struct Vlp16PacketContents {
  std::uint32_t timestamp_us_past_hour = 0;                 // < 3.6e9
  std::array<std::uint16_t, 12> block_azimuth_centideg{};   // azimuth of each block's first firing, < 36000
  std::array<Vlp16Firing, 24> firings{};                    // block b holds firings 2b and 2b+1
  std::uint8_t return_mode = 0x37;
  std::uint8_t product_id = 0x22;
};

class Vlp16PacketEncoder {
 public:
  static constexpr double kDistanceResolutionM = 0.002;
  // Writes one data packet; ranges are rounded to the nearest 2 mm.
  static void encode(const Vlp16PacketContents& contents, std::span<std::byte, 1206> out);
  // Writes a position packet: zeros except timestamp, PPS status and the NMEA text (truncated to
  // 127 bytes; empty → no sentence).
  static void encode_position(std::uint32_t timestamp_us_past_hour, VelodynePpsStatus pps,
                              std::string_view nmea, std::span<std::byte, 512> out);
  // The 16-bit distance field for a range (0 = no return).
  static std::uint16_t distance_units(float range_m);
};

}  // namespace cairn::drivers
