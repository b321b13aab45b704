#include "cairn/drivers/velodyne/velodyne_position_packet.h"

#include <cctype>

#include "cairn/drivers/velodyne/velodyne_packet_layout.h"
#include "le_bytes.h"

namespace cairn::drivers {
namespace {

constexpr std::size_t kTopTemperatureOffset = 187;
constexpr std::size_t kBottomTemperatureOffset = 188;
constexpr std::size_t kTimestampOffset = 198;
constexpr std::size_t kPpsOffset = 202;
constexpr std::size_t kNmeaOffset = 206;
constexpr std::size_t kNmeaBytes = 128;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

bool nmea_checksum_ok(const std::string& sentence) {
  if (sentence.size() < 4 || sentence[0] != '$') return false;
  const std::size_t star = sentence.find('*');
  if (star == std::string::npos || star + 3 > sentence.size()) return false;
  unsigned sum = 0;
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(sentence[i]);
  const int hi = hex_value(sentence[star + 1]);
  const int lo = hex_value(sentence[star + 2]);
  return hi >= 0 && lo >= 0 && static_cast<unsigned>(hi * 16 + lo) == sum;
}

Result<VelodynePositionPacket> decode_velodyne_position_packet(std::span<const std::byte> packet) {
  using velodyne_detail::read_u32le;
  using velodyne_detail::read_u8;
  if (packet.size() != velodyne_layout::kPositionPacketBytes) {
    return Error{"velodyne position packet: expected 512 bytes, got " + std::to_string(packet.size())};
  }
  VelodynePositionPacket p;
  p.timestamp_us_past_hour = read_u32le(packet, kTimestampOffset);
  if (p.timestamp_us_past_hour >= velodyne_layout::kMicrosecondsPerHour) {
    return Error{"velodyne position packet: timestamp beyond one hour at byte offset 198"};
  }
  const std::uint8_t pps = read_u8(packet, kPpsOffset);
  p.pps_status = pps <= 3 ? static_cast<VelodynePpsStatus>(pps) : VelodynePpsStatus::kInvalid;
  p.top_board_temperature_c = read_u8(packet, kTopTemperatureOffset);
  p.bottom_board_temperature_c = read_u8(packet, kBottomTemperatureOffset);
  for (std::size_t i = 0; i < kNmeaBytes; ++i) {
    const char c = static_cast<char>(read_u8(packet, kNmeaOffset + i));
    if (c == '\0') break;
    p.nmea.push_back(c);
  }
  while (!p.nmea.empty() && (p.nmea.back() == '\r' || p.nmea.back() == '\n')) p.nmea.pop_back();
  p.nmea_present = !p.nmea.empty() && p.nmea.front() == '$';
  p.nmea_checksum_ok = p.nmea_present && nmea_checksum_ok(p.nmea);
  return p;
}

}  // namespace cairn::drivers
