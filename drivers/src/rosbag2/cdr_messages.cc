#include "cairn/drivers/rosbag2/cdr_messages.h"

#include <fmt/format.h>

namespace cairn::drivers {
namespace {

std::uint32_t load_u32(const std::byte* p, bool big_endian) {
  const auto b = [p](int i) { return static_cast<std::uint32_t>(std::to_integer<std::uint8_t>(p[i])); };
  if (big_endian) return (b(0) << 24) | (b(1) << 16) | (b(2) << 8) | b(3);
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24);
}

}  // namespace

Result<CdrCursor> CdrCursor::open(std::span<const std::byte> message) {
  if (message.size() < 4) {
    return Error{fmt::format("CDR message of {} bytes is shorter than the 4-byte encapsulation header", message.size())};
  }
  const auto b0 = std::to_integer<std::uint8_t>(message[0]);
  const auto b1 = std::to_integer<std::uint8_t>(message[1]);
  if (b0 != 0 || b1 > 1) {
    return Error{fmt::format("CDR encapsulation {:02X} {:02X} at byte offset 0 is not plain CDR (00 00 or 00 01)", b0, b1)};
  }
  return CdrCursor(message, b1 == 0);
}

Result<void> CdrCursor::align_and_check(std::size_t alignment, std::size_t size, const char* field) {
  const std::size_t body = offset_ - 4;
  const std::size_t aligned = 4 + (body + alignment - 1) / alignment * alignment;
  if (aligned > message_.size() || size > message_.size() - aligned) {
    return Error{fmt::format("CDR field '{}' at byte offset {} needs {} bytes, the message has {}", field, aligned,
                             size, message_.size())};
  }
  offset_ = aligned;
  return {};
}

Result<std::uint32_t> CdrCursor::read_u32(const char* field) {
  if (auto r = align_and_check(4, 4, field); !r) return r.error();
  const std::uint32_t v = load_u32(message_.data() + offset_, big_endian_);
  offset_ += 4;
  return v;
}

Result<std::int32_t> CdrCursor::read_i32(const char* field) {
  auto u = read_u32(field);
  if (!u) return u.error();
  return static_cast<std::int32_t>(*u);
}

Result<std::string> CdrCursor::read_string(const char* field) {
  const std::size_t at = offset_;
  auto length = read_u32(field);
  if (!length) return length.error();
  if (*length == 0) return std::string();  // some writers omit the NUL of an empty string
  if (*length > remaining()) {
    return Error{fmt::format("CDR string '{}' at byte offset {} claims {} bytes, {} remain", field, at, *length,
                             remaining())};
  }
  const char* chars = reinterpret_cast<const char*>(message_.data() + offset_);
  std::string s(chars, *length - 1);  // without the NUL
  offset_ += *length;
  return s;
}

Result<std::span<const std::byte>> CdrCursor::read_bytes(std::size_t n, const char* field) {
  if (auto r = align_and_check(1, n, field); !r) return r.error();
  const auto s = message_.subspan(offset_, n);
  offset_ += n;
  return s;
}

Result<Time> CdrCursor::read_time(const char* field) {
  const std::size_t at = offset_;
  auto sec = read_i32(field);
  if (!sec) return sec.error();
  auto nsec = read_u32(field);
  if (!nsec) return nsec.error();
  if (*nsec >= 1'000'000'000U) {
    return Error{fmt::format("CDR time '{}' at byte offset {} has nanosec {} >= 1e9", field, at, *nsec)};
  }
  return Time::from_ns(static_cast<std::int64_t>(*sec) * 1'000'000'000LL + static_cast<std::int64_t>(*nsec));
}

Result<VelodyneScanMessage> parse_velodyne_scan_cdr(std::span<const std::byte> message) {
  auto cursor = CdrCursor::open(message);
  if (!cursor) return cursor.error();
  CdrCursor& c = *cursor;
  VelodyneScanMessage out;
  auto stamp = c.read_time("header.stamp");
  if (!stamp) return stamp.error();
  out.stamp = *stamp;
  auto frame = c.read_string("header.frame_id");
  if (!frame) return frame.error();
  out.frame_id = std::move(*frame);
  const std::size_t count_at = c.offset();
  auto count = c.read_u32("packets.size");
  if (!count) return count.error();
  constexpr std::size_t kMinPacketBytes = 8 + kVelodyneScanPacketBytes;
  if (*count > c.remaining() / kMinPacketBytes) {
    return Error{fmt::format("VelodyneScan at byte offset {} claims {} packets, only {} bytes remain", count_at, *count,
                             c.remaining())};
  }
  out.packets.reserve(*count);
  for (std::uint32_t i = 0; i < *count; ++i) {
    auto t = c.read_time("packets[].stamp");
    if (!t) return t.error();
    auto data = c.read_bytes(kVelodyneScanPacketBytes, "packets[].data");
    if (!data) return data.error();
    out.packets.push_back({*t, *data});
  }
  return out;
}

Result<std::span<const std::byte>> parse_ouster_packet_msg_cdr(std::span<const std::byte> message) {
  auto cursor = CdrCursor::open(message);
  if (!cursor) return cursor.error();
  const std::size_t at = cursor->offset();
  auto size = cursor->read_u32("buf.size");
  if (!size) return size.error();
  if (*size > cursor->remaining()) {
    return Error{fmt::format("PacketMsg buf at byte offset {} claims {} bytes, {} remain", at, *size,
                             cursor->remaining())};
  }
  return cursor->read_bytes(*size, "buf");
}

}  // namespace cairn::drivers
