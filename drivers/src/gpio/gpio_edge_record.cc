#include "cairn/drivers/gpio/gpio_edge_record.h"

#include <string>

#include "../velodyne/le_bytes.h"

namespace cairn::drivers {
namespace {

using velodyne_detail::read_u16le;
using velodyne_detail::read_u32le;
using velodyne_detail::read_u8;
using velodyne_detail::write_u16le;
using velodyne_detail::write_u32le;
using velodyne_detail::write_u8;

constexpr std::uint32_t kMagic = 0x45495047;  // "GPIE" read little-endian
constexpr std::uint8_t kKnownFlags =
    GpioEdgeRecordFlags::kEventTimeFromRealtime | GpioEdgeRecordFlags::kEventTimeIsReceiveTime;

void write_i64le(std::span<std::byte> out, std::size_t off, std::int64_t v) {
  const auto u = static_cast<std::uint64_t>(v);
  write_u32le(out, off, static_cast<std::uint32_t>(u & 0xFFFFFFFFU));
  write_u32le(out, off + 4, static_cast<std::uint32_t>(u >> 32));
}

std::int64_t read_i64le(std::span<const std::byte> in, std::size_t off) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(read_u32le(in, off)) |
                                   (static_cast<std::uint64_t>(read_u32le(in, off + 4)) << 32));
}

Error reject(const std::string& what, std::size_t offset) {
  return Error{"GPIO edge record: " + what + " at byte " + std::to_string(offset)};
}

}  // namespace

Result<std::size_t> encode_gpio_edge_record(const GpioEdgeRecord& record, std::span<std::byte> out) {
  if (out.size() < kGpioEdgeRecordBytes) {
    return Error{"GPIO edge record: buffer of " + std::to_string(out.size()) + " bytes, need 32"};
  }
  write_u32le(out, 0, kMagic);
  write_u16le(out, 4, kGpioEdgeRecordVersion);
  write_u8(out, 6, record.edge.direction == GpioEdge::Direction::kFalling ? 1 : 0);
  write_u8(out, 7, record.flags);
  write_u32le(out, 8, record.edge.line);
  write_u32le(out, 12, 0);
  write_i64le(out, 16, record.edge.event_time.ns());
  write_i64le(out, 24, record.edge.receive_time.ns());
  return kGpioEdgeRecordBytes;
}

Result<GpioEdgeRecord> decode_gpio_edge_record(std::span<const std::byte> bytes) {
  if (bytes.size() != kGpioEdgeRecordBytes) {
    return reject("size " + std::to_string(bytes.size()) + " instead of 32", bytes.size() < 32 ? bytes.size() : 32);
  }
  if (read_u32le(bytes, 0) != kMagic) return reject("wrong magic (not GPIE)", 0);
  const std::uint16_t version = read_u16le(bytes, 4);
  if (version != kGpioEdgeRecordVersion) return reject("unsupported version " + std::to_string(version), 4);
  const std::uint8_t direction = read_u8(bytes, 6);
  if (direction > 1) return reject("bad direction " + std::to_string(direction), 6);
  GpioEdgeRecord record;
  record.flags = read_u8(bytes, 7);
  if ((record.flags & ~kKnownFlags) != 0) return reject("unknown flags", 7);
  if (read_u32le(bytes, 12) != 0) return reject("non-zero reserved field", 12);
  const std::int64_t event_ns = read_i64le(bytes, 16);
  const std::int64_t receive_ns = read_i64le(bytes, 24);
  if (event_ns < 0) return reject("negative event time", 16);
  if (receive_ns < 0) return reject("negative receive time", 24);
  record.edge.direction = direction == 1 ? GpioEdge::Direction::kFalling : GpioEdge::Direction::kRising;
  record.edge.line = read_u32le(bytes, 8);
  record.edge.event_time = Time::from_ns(event_ns);
  record.edge.receive_time = Time::from_ns(receive_ns);
  return record;
}

}  // namespace cairn::drivers
