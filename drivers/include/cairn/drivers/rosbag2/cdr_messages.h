#pragma once
// Pure CDR (XCDR1, the ROS 2 default) deserialisation of the packet messages `cairn import rosbag2`
// understands. No I/O, no allocation beyond the output vectors; spans point into the caller's buffer.
//
// Wire format: 4-byte encapsulation header (00 01 = little-endian CDR, 00 00 = big-endian CDR,
// options ignored), then the fields, each aligned to its own size relative to the byte after the
// header. Strings: uint32 length including the NUL, the characters, the NUL. Sequences: uint32 count
// then the elements. Fixed arrays: the elements only.
//
//   velodyne_msgs/msg/VelodyneScan: std_msgs/Header header {builtin_interfaces/Time stamp {int32 sec,
//     uint32 nanosec}, string frame_id}, VelodynePacket[] packets {Time stamp, uint8[1206] data}
//   ouster_sensor_msgs/msg/PacketMsg (ouster-ros ≥ 0.10; ouster_msgs/msg/PacketMsg before): uint8[] buf
//
// Every error names the byte offset (from the start of the message, header included) and the field.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

// Sequential CDR field reader with alignment and bounds checks.
class CdrCursor {
 public:
  // Error for a message shorter than the header or with an unknown representation identifier.
  static Result<CdrCursor> open(std::span<const std::byte> message);

  Result<std::uint32_t> read_u32(const char* field);
  Result<std::int32_t> read_i32(const char* field);
  Result<std::string> read_string(const char* field);
  // `n` raw bytes (uint8 array), no alignment.
  Result<std::span<const std::byte>> read_bytes(std::size_t n, const char* field);
  // builtin_interfaces/Time → Time (sec·1e9 + nanosec); nanosec ≥ 1e9 is an error.
  Result<Time> read_time(const char* field);

  std::size_t offset() const { return offset_; }  // from the message start
  std::size_t remaining() const { return message_.size() - offset_; }
  bool big_endian() const { return big_endian_; }

 private:
  CdrCursor(std::span<const std::byte> message, bool big_endian) : message_(message), big_endian_(big_endian) {}
  Result<void> align_and_check(std::size_t alignment, std::size_t size, const char* field);

  std::span<const std::byte> message_;
  std::size_t offset_ = 4;
  bool big_endian_ = false;
};

struct VelodyneScanPacket {
  Time stamp;                       // packet receive stamp set by the ROS driver
  std::span<const std::byte> data;  // 1206 bytes, into the message buffer
};

struct VelodyneScanMessage {
  Time stamp;
  std::string frame_id;
  std::vector<VelodyneScanPacket> packets;
};

inline constexpr std::size_t kVelodyneScanPacketBytes = 1206;

// Errors: truncated fields, a packet count that cannot fit in the remaining bytes. Trailing bytes
// after the last packet are allowed (CDR padding).
Result<VelodyneScanMessage> parse_velodyne_scan_cdr(std::span<const std::byte> message);

// ouster PacketMsg → its buf bytes (a span into the message).
Result<std::span<const std::byte>> parse_ouster_packet_msg_cdr(std::span<const std::byte> message);

}  // namespace cairn::drivers
