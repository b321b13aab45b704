#include "cairn/drivers/can/can_signal.h"

#include <cmath>
#include <limits>
#include <string>

namespace cairn::drivers {
namespace {

std::uint64_t field_mask(unsigned bits) { return bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1; }

}  // namespace

bool signal_matches(const CanSignalSpec& spec, const CanFrame& frame) {
  return !frame.rtr && !frame.error && frame.extended == spec.extended && frame.id == spec.can_id;
}

Result<std::int64_t> read_signal_raw(const CanSignalSpec& spec, std::span<const std::uint8_t> payload) {
  const std::size_t end = std::size_t{spec.offset_bytes} + spec.length_bytes;
  if (spec.length_bytes == 0 || spec.length_bytes > 8) return Error{"signal length must be 1..8 bytes"};
  if (payload.size() < end) {
    return Error{"payload of " + std::to_string(payload.size()) + " bytes, signal needs bytes " +
                 std::to_string(spec.offset_bytes) + ".." + std::to_string(end - 1)};
  }
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < spec.length_bytes; ++i) {
    const std::size_t index = spec.byte_order == ByteOrder::kLittleEndian ? spec.offset_bytes + spec.length_bytes - 1 - i
                                                                         : spec.offset_bytes + i;
    value = value << 8 | payload[index];
  }
  const unsigned bits = 8U * spec.length_bytes;
  if (spec.is_signed && bits < 64 && (value >> (bits - 1)) != 0) value |= ~field_mask(bits);
  return static_cast<std::int64_t>(value);
}

Result<bool> write_signal_raw(const CanSignalSpec& spec, std::int64_t raw, std::span<std::uint8_t> payload) {
  const std::size_t end = std::size_t{spec.offset_bytes} + spec.length_bytes;
  if (spec.length_bytes == 0 || spec.length_bytes > 8) return Error{"signal length must be 1..8 bytes"};
  if (payload.size() < end) return Error{"payload too short for the signal"};
  const unsigned bits = 8U * spec.length_bytes;
  bool saturated = false;
  if (bits < 64) {
    std::int64_t low = 0;
    std::int64_t high = 0;
    if (spec.is_signed) {
      high = static_cast<std::int64_t>(field_mask(bits - 1));
      low = -high - 1;
    } else {
      high = static_cast<std::int64_t>(field_mask(bits));
    }
    if (raw < low) { raw = low; saturated = true; }
    if (raw > high) { raw = high; saturated = true; }
  } else if (!spec.is_signed && raw < 0) {
    raw = 0;
    saturated = true;
  }
  auto value = static_cast<std::uint64_t>(raw);
  for (std::size_t i = 0; i < spec.length_bytes; ++i) {
    const std::size_t index = spec.byte_order == ByteOrder::kLittleEndian ? spec.offset_bytes + i
                                                                         : spec.offset_bytes + spec.length_bytes - 1 - i;
    payload[index] = static_cast<std::uint8_t>(value & 0xFF);
    value >>= 8;
  }
  return saturated;
}

Result<void> validate_signal_spec(const CanSignalSpec& spec) {
  if (spec.length_bytes == 0 || spec.length_bytes > 8) return Error{"length_bytes must be 1..8"};
  if (std::size_t{spec.offset_bytes} + spec.length_bytes > kCanFdMaxData) return Error{"signal beyond byte 63"};
  if ((spec.can_id & ~(spec.extended ? kCanEffMask : kCanSffMask)) != 0) {
    return Error{spec.extended ? "extended id above 0x1FFFFFFF" : "standard id above 0x7FF"};
  }
  if (!std::isfinite(spec.scale) || spec.scale == 0.0) return Error{"scale must be finite and non-zero"};
  return {};
}

std::int64_t CounterUnwrapper::unwrap(std::int64_t raw) {
  const std::uint64_t mask = field_mask(bits_);
  const std::uint64_t current = static_cast<std::uint64_t>(raw) & mask;
  if (!have_previous_) {
    have_previous_ = true;
    previous_raw_ = current;
    accumulated_ = raw;
    return accumulated_;
  }
  std::uint64_t step = (current - previous_raw_) & mask;
  std::int64_t signed_step = 0;
  if (bits_ >= 64) {
    signed_step = static_cast<std::int64_t>(step);
  } else if (step > (mask >> 1)) {
    signed_step = -static_cast<std::int64_t>((mask - step) + 1);
  } else {
    signed_step = static_cast<std::int64_t>(step);
  }
  previous_raw_ = current;
  // Wrapping add: a 64-bit counter that overflows int64 keeps its modular meaning.
  accumulated_ = static_cast<std::int64_t>(static_cast<std::uint64_t>(accumulated_) + static_cast<std::uint64_t>(signed_step));
  return accumulated_;
}

}  // namespace cairn::drivers
