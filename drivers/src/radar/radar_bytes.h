#pragma once
// Explicit little- and big-endian field reads/writes for the radar codecs (no struct casts). TI
// mmWave frames are little-endian; Continental SOME/IP payloads are big-endian (network order).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers::radar_detail {

inline std::uint8_t read_u8(std::span<const std::byte> b, std::size_t off) { return static_cast<std::uint8_t>(b[off]); }
inline std::uint16_t read_u16le(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint16_t>(read_u8(b, off) | (read_u8(b, off + 1) << 8));
}
inline std::uint32_t read_u32le(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint32_t>(read_u8(b, off)) | (static_cast<std::uint32_t>(read_u8(b, off + 1)) << 8) |
         (static_cast<std::uint32_t>(read_u8(b, off + 2)) << 16) | (static_cast<std::uint32_t>(read_u8(b, off + 3)) << 24);
}
inline std::int16_t read_i16le(std::span<const std::byte> b, std::size_t off) {
  return std::bit_cast<std::int16_t>(read_u16le(b, off));
}
inline std::int32_t read_i32le(std::span<const std::byte> b, std::size_t off) {
  return std::bit_cast<std::int32_t>(read_u32le(b, off));
}
inline float read_f32le(std::span<const std::byte> b, std::size_t off) { return std::bit_cast<float>(read_u32le(b, off)); }

inline std::uint16_t read_u16be(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint16_t>((read_u8(b, off) << 8) | read_u8(b, off + 1));
}
inline std::uint32_t read_u32be(std::span<const std::byte> b, std::size_t off) {
  return (static_cast<std::uint32_t>(read_u8(b, off)) << 24) | (static_cast<std::uint32_t>(read_u8(b, off + 1)) << 16) |
         (static_cast<std::uint32_t>(read_u8(b, off + 2)) << 8) | static_cast<std::uint32_t>(read_u8(b, off + 3));
}
inline std::uint64_t read_u64be(std::span<const std::byte> b, std::size_t off) {
  return (static_cast<std::uint64_t>(read_u32be(b, off)) << 32) | read_u32be(b, off + 4);
}
inline float read_f32be(std::span<const std::byte> b, std::size_t off) { return std::bit_cast<float>(read_u32be(b, off)); }

inline void write_u8(std::span<std::byte> b, std::size_t off, std::uint8_t v) { b[off] = static_cast<std::byte>(v); }
inline void write_u16le(std::span<std::byte> b, std::size_t off, std::uint16_t v) {
  write_u8(b, off, static_cast<std::uint8_t>(v & 0xFF));
  write_u8(b, off + 1, static_cast<std::uint8_t>(v >> 8));
}
inline void write_u32le(std::span<std::byte> b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) write_u8(b, off + i, static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
}
inline void write_f32le(std::span<std::byte> b, std::size_t off, float v) { write_u32le(b, off, std::bit_cast<std::uint32_t>(v)); }
inline void write_u16be(std::span<std::byte> b, std::size_t off, std::uint16_t v) {
  write_u8(b, off, static_cast<std::uint8_t>(v >> 8));
  write_u8(b, off + 1, static_cast<std::uint8_t>(v & 0xFF));
}
inline void write_u32be(std::span<std::byte> b, std::size_t off, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) write_u8(b, off + i, static_cast<std::uint8_t>((v >> (8 * (3 - i))) & 0xFF));
}
inline void write_f32be(std::span<std::byte> b, std::size_t off, float v) { write_u32be(b, off, std::bit_cast<std::uint32_t>(v)); }

}  // namespace cairn::drivers::radar_detail
