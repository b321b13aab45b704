#pragma once
// The raw-recording form of one GPIO edge (StreamKind::kGpio): exactly 32 bytes, little-endian.
//
//   offset size field
//        0    4 magic "GPIE" (47 50 49 45)
//        4    2 version (1)
//        6    1 direction (0 rising, 1 falling)
//        7    1 flags (GpioEdgeRecordFlags)
//        8    4 line (offset on the chip)
//       12    4 reserved (0)
//       16    8 event_time_ns (kernel edge time, CLOCK_MONOTONIC)
//       24    8 receive_time_ns (host CLOCK_MONOTONIC when read)
//
// Pure functions (decode is fuzzed); no allocation except in error messages.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/core/measurements.h"
#include "cairn/core/result.h"

namespace cairn::drivers {

inline constexpr std::size_t kGpioEdgeRecordBytes = 32;
inline constexpr std::uint16_t kGpioEdgeRecordVersion = 1;

struct GpioEdgeRecordFlags {
  static constexpr std::uint8_t kEventTimeFromRealtime = 1U << 0;  // kernel < 5.7: converted from CLOCK_REALTIME
  static constexpr std::uint8_t kEventTimeIsReceiveTime = 1U << 1;  // kernel stamp implausible: receive time used
};

struct GpioEdgeRecord {
  GpioEdge edge;
  std::uint8_t flags = 0;
};

// Writes 32 bytes into out; Error when out is shorter. Returns kGpioEdgeRecordBytes.
Result<std::size_t> encode_gpio_edge_record(const GpioEdgeRecord& record, std::span<std::byte> out);

// Rejects (reason and byte offset in the message) any size other than 32, wrong magic, unknown
// version, direction > 1, unknown flag bits, non-zero reserved bytes and negative times.
Result<GpioEdgeRecord> decode_gpio_edge_record(std::span<const std::byte> bytes);

}  // namespace cairn::drivers
