#pragma once
// A numeric field inside a CAN frame, described as data (the "YAML-described decoding" of encoder
// frames): which frame (id, standard/extended), where (byte offset and length), how (byte order,
// signedness) and what it means (scale to physical units, counter wrap). Pure functions; no allocation
// except on the error path.

#include <cstdint>
#include <span>

#include "cairn/core/result.h"
#include "cairn/drivers/can/can_frame.h"

namespace cairn::drivers {

enum class ByteOrder : std::uint8_t { kLittleEndian, kBigEndian };

struct CanSignalSpec {
  std::uint32_t can_id = 0;     // 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;
  std::uint8_t offset_bytes = 0;  // first byte in the payload
  std::uint8_t length_bytes = 4;  // 1..8
  ByteOrder byte_order = ByteOrder::kLittleEndian;  // CANopen: little-endian
  bool is_signed = true;
  double scale = 1.0;           // physical value = raw × scale (e.g. m/s per count)
  bool counter_wrap = false;    // the raw value is a wrapping counter: unwrap with CounterUnwrapper
};

// True when `frame` is a data frame (not RTR, not error) with the signal's id and id kind.
bool signal_matches(const CanSignalSpec& spec, const CanFrame& frame);

// The raw integer (sign-extended when is_signed). Error when the payload is shorter than
// offset_bytes + length_bytes.
Result<std::int64_t> read_signal_raw(const CanSignalSpec& spec, std::span<const std::uint8_t> payload);

// Writes `raw` (saturated to the field's range) into payload[offset, offset+length). Error when the
// payload is too short. Returns true in the Result when the value had to be saturated.
Result<bool> write_signal_raw(const CanSignalSpec& spec, std::int64_t raw, std::span<std::uint8_t> payload);

// Checks a spec: length 1..8, id within its mask, offset + length ≤ 64, finite non-zero scale.
Result<void> validate_signal_spec(const CanSignalSpec& spec);

// Extends a wrapping N-bit counter (N = 8 × length_bytes) to a continuous int64: every step is taken
// as the shortest way around the circle, so a single step must be smaller than half the range
// (2^31 counts for a 32-bit position). The first value passes through unchanged.
class CounterUnwrapper {
 public:
  explicit CounterUnwrapper(unsigned bits = 32) : bits_(bits) {}
  std::int64_t unwrap(std::int64_t raw);
  void reset() { have_previous_ = false; }

 private:
  unsigned bits_;
  bool have_previous_ = false;
  std::uint64_t previous_raw_ = 0;
  std::int64_t accumulated_ = 0;
};

}  // namespace cairn::drivers
