#pragma once
// Explicit little-endian reads for the Ouster codecs (no struct casts).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers::ouster_detail {

inline std::uint64_t read_le(std::span<const std::byte> b, std::size_t off, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[off + i]) << (8 * i);
  return v;
}
inline std::uint8_t read_u8(std::span<const std::byte> b, std::size_t off) { return static_cast<std::uint8_t>(b[off]); }
inline std::uint16_t read_u16(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint16_t>(read_le(b, off, 2));
}
inline std::uint32_t read_u32(std::span<const std::byte> b, std::size_t off) {
  return static_cast<std::uint32_t>(read_le(b, off, 4));
}
inline std::uint64_t read_u64(std::span<const std::byte> b, std::size_t off) { return read_le(b, off, 8); }
inline float read_f32(std::span<const std::byte> b, std::size_t off) {
  return std::bit_cast<float>(read_u32(b, off));
}

}  // namespace cairn::drivers::ouster_detail
