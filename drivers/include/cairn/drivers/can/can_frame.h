#pragma once
// One CAN frame as a plain value, and its conversion to and from the kernel's wire layout (struct
// can_frame, 16 bytes / struct canfd_frame, 72 bytes; protocols.md §4.1). The wire layout is what both
// the live CanSocket and the candump log source deliver, so every decoder starts from the same bytes.
//
// can_id in the wire struct is a u32 in host byte order (this code targets little-endian hosts, as the
// kernel struct does on x86-64/arm64); payload bytes are in bus order. Pure functions, no allocation.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/core/result.h"

namespace cairn::drivers {

inline constexpr std::uint32_t kCanEffFlag = 0x80000000U;  // CAN_EFF_FLAG: 29-bit identifier
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000U;  // CAN_RTR_FLAG: remote request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // CAN_ERR_FLAG: driver error frame
inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFU;
inline constexpr std::uint8_t kCanFdBrs = 0x01;  // bit-rate switch
inline constexpr std::uint8_t kCanFdEsi = 0x02;  // error-state indicator
inline constexpr std::uint8_t kCanFdFdf = 0x04;  // marks FD in dual-use structs
inline constexpr std::size_t kCanMaxData = 8;
inline constexpr std::size_t kCanFdMaxData = 64;

struct CanFrame {
  // Identifier without flag bits: 11 bits for standard frames, 29 for extended ones. For error frames
  // (error == true) the error class bits (CAN_ERR_*, §4.3).
  std::uint32_t id = 0;
  bool extended = false;
  bool rtr = false;
  bool error = false;
  bool fd = false;            // CAN FD frame (then len may be up to 64 and flags apply)
  std::uint8_t fd_flags = 0;  // CANFD_BRS | CANFD_ESI (FD frames only)
  std::uint8_t len = 0;       // payload length: 0..8 classic (for RTR: the requested length), 0..64 FD
  std::uint8_t raw_dlc = 0;   // len8_dlc: raw DLC 9..15 of an 8-byte classic frame, 0 when absent
  std::array<std::uint8_t, kCanFdMaxData> data{};

  std::span<const std::uint8_t> payload() const { return {data.data(), rtr ? std::size_t{0} : len}; }
  // The can_id word of the wire struct: id plus EFF/RTR/ERR flags.
  std::uint32_t wire_id() const;
  bool operator==(const CanFrame&) const = default;
};

// Valid CAN FD payload lengths: 0..8, 12, 16, 20, 24, 32, 48, 64.
bool is_valid_canfd_length(std::size_t len);

// Writes the wire struct into `out` (at least 16 bytes for classic, 72 for FD frames) and returns its
// size (16 or 72). Error when the frame is inconsistent (len too large, id beyond its mask, FD+RTR,
// raw_dlc outside 9..15 or on a frame whose len is not 8) or `out` is too small.
Result<std::size_t> encode_wire_frame(const CanFrame& frame, std::span<std::byte> out);

// Reads a wire struct: 16 bytes = struct can_frame, 72 bytes = struct canfd_frame. Error (with the
// reason) for any other size, len beyond the struct's maximum, an invalid FD length, or an id with bits
// above its mask.
Result<CanFrame> decode_wire_frame(std::span<const std::byte> bytes);

}  // namespace cairn::drivers
