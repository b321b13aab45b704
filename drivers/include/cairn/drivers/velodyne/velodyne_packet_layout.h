#pragma once
// Field layout of the 1206-byte Velodyne data packet (protocols.md §1.2), as data. Shared by the
// decoder and the VLP-16 encoder so both read the same table.

#include <cstddef>
#include <cstdint>

namespace cairn::drivers::velodyne_layout {

inline constexpr std::size_t kDataPacketBytes = 1206;
inline constexpr std::size_t kPositionPacketBytes = 512;
inline constexpr std::size_t kBlocks = 12;
inline constexpr std::size_t kBlockBytes = 100;
inline constexpr std::size_t kSlotsPerBlock = 32;
inline constexpr std::size_t kSlotBytes = 3;
inline constexpr std::size_t kBlockFlagOffset = 0;      // + 100·b, u16 LE
inline constexpr std::size_t kBlockAzimuthOffset = 2;   // + 100·b, u16 LE, 0.01°
inline constexpr std::size_t kSlotDistanceOffset = 4;   // + 100·b + 3·k, u16 LE, distance units
inline constexpr std::size_t kSlotIntensityOffset = 6;  // + 100·b + 3·k, u8
inline constexpr std::size_t kTimestampOffset = 1200;   // u32 LE, µs past the hour
inline constexpr std::size_t kReturnModeOffset = 1204;
inline constexpr std::size_t kProductIdOffset = 1205;

inline constexpr std::uint16_t kUpperBlockFlag = 0xEEFF;  // bytes FF EE
inline constexpr std::uint16_t kAzimuthUnits = 36000;     // 0.01° per unit
inline constexpr std::uint32_t kMicrosecondsPerHour = 3'600'000'000U;

inline constexpr std::uint8_t kReturnStrongest = 0x37;
inline constexpr std::uint8_t kReturnLast = 0x38;
inline constexpr std::uint8_t kReturnDual = 0x39;

inline constexpr std::uint8_t kProductHdl32e = 0x21;
inline constexpr std::uint8_t kProductVlp16 = 0x22;
inline constexpr std::uint8_t kProductPuckHiRes = 0x24;
inline constexpr std::uint8_t kProductVlp32c = 0x28;

constexpr std::size_t block_offset(std::size_t b) { return b * kBlockBytes; }
constexpr std::size_t slot_offset(std::size_t b, std::size_t k) { return b * kBlockBytes + kSlotDistanceOffset + k * kSlotBytes; }

}  // namespace cairn::drivers::velodyne_layout
