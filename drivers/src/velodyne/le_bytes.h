#pragma once
// Explicit little-endian field reads/writes for the Velodyne packet codecs (no struct casts).

#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers::velodyne_detail {

inline std::uint8_t read_u8(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint8_t>(b[off]);
}
inline std::uint16_t read_u16le(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint16_t>(read_u8(b, off) | (read_u8(b, off + 1) << 8));
}
inline std::uint32_t read_u32le(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint32_t>(read_u8(b, off)) | (static_cast<std::uint32_t>(read_u8(b, off + 1)) << 8) |
         (static_cast<std::uint32_t>(read_u8(b, off + 2)) << 16) | (static_cast<std::uint32_t>(read_u8(b, off + 3)) << 24);
}
inline void write_u8(std::span<std::byte> b, std::size_t off, std::uint8_t v) { b[off] = static_cast<std::byte>(v); }
inline void write_u16le(std::span<std::byte> b, std::size_t off, std::uint16_t v) {
  write_u8(b, off, static_cast<std::uint8_t>(v & 0xFF));
  write_u8(b, off + 1, static_cast<std::uint8_t>(v >> 8));
}
inline void write_u32le(std::span<std::byte> b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) write_u8(b, off + i, static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}

}  // namespace cairn::drivers::velodyne_detail
