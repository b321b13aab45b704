#pragma once
// Explicit big-endian reads/writes for the Xsens codecs (protocols.md §3.1: every multi-byte field is
// BE, floats IEEE-754 BE). No struct casts; callers check bounds first.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers::xsens_detail {

inline std::uint8_t read_u8(std::span<const std::byte> b, std::size_t off) { return static_cast<std::uint8_t>(b[off]); }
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
inline std::int16_t read_i16be(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::int16_t>(read_u16be(b, off));
}
inline std::int32_t read_i32be(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::int32_t>(read_u32be(b, off));
}
inline float read_f32be(std::span<const std::byte> b, std::size_t off) { return std::bit_cast<float>(read_u32be(b, off)); }
inline double read_f64be(std::span<const std::byte> b, std::size_t off) { return std::bit_cast<double>(read_u64be(b, off)); }

// Fixed 12.20: i32 / 2^20.
inline double read_fp1220(std::span<const std::byte> b, std::size_t off) {
  return static_cast<double>(read_i32be(b, off)) / 1048576.0;
}
// Fixed 16.32: u32 fractional part, then i16 integer part (both BE); a 48-bit two's-complement value
// / 2^32. |value · 2^32| < 2^47, so the double is exact.
inline double read_fp1632(std::span<const std::byte> b, std::size_t off) {
  const std::int64_t whole = read_i16be(b, off + 4);
  const std::int64_t fixed = whole * 4294967296LL + static_cast<std::int64_t>(read_u32be(b, off));
  return static_cast<double>(fixed) / 4294967296.0;
}

inline void write_u8(std::span<std::byte> b, std::size_t off, std::uint8_t v) { b[off] = static_cast<std::byte>(v); }
inline void write_u16be(std::span<std::byte> b, std::size_t off, std::uint16_t v) {
  write_u8(b, off, static_cast<std::uint8_t>(v >> 8));
  write_u8(b, off + 1, static_cast<std::uint8_t>(v & 0xFF));
}

}  // namespace cairn::drivers::xsens_detail
