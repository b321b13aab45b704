#pragma once
// Pure decoder of the 512-byte Velodyne position (telemetry) packet, port 8308 (protocols.md §1.9).
// Only the fields every firmware sets are decoded: timestamp, PPS status, NMEA sentence; plus the
// VLP-16 (2018+) temperature bytes as raw values.

#include <cstdint>
#include <span>
#include <string>

#include "cairn/core/result.h"

namespace cairn::drivers {

enum class VelodynePpsStatus : std::uint8_t { kAbsent = 0, kSynchronizing = 1, kLocked = 2, kError = 3, kInvalid = 255 };

struct VelodynePositionPacket {
  std::uint32_t timestamp_us_past_hour = 0;  // offset 198, same clock as the data packets
  VelodynePpsStatus pps_status = VelodynePpsStatus::kAbsent;  // offset 202 (kInvalid for values > 3)
  std::string nmea;           // offset 206, up to 128 bytes, NUL padding and trailing CR/LF removed
  bool nmea_present = false;  // starts with '$'
  bool nmea_checksum_ok = false;  // XOR between '$' and '*' equals the two hex digits after '*'
  std::uint8_t top_board_temperature_c = 0;     // offset 187 (0 on older firmware)
  std::uint8_t bottom_board_temperature_c = 0;  // offset 188
};

// Errors: size != 512, timestamp beyond one hour (naming byte offset 198).
Result<VelodynePositionPacket> decode_velodyne_position_packet(std::span<const std::byte> packet);

// True when `sentence` ("$...*hh") carries a correct NMEA checksum.
bool nmea_checksum_ok(const std::string& sentence);

}  // namespace cairn::drivers
