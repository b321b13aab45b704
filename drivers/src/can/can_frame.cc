#include "cairn/drivers/can/can_frame.h"

#include <cstring>
#include <string>

namespace cairn::drivers {
namespace {

constexpr std::size_t kClassicBytes = 16;  // CAN_MTU
constexpr std::size_t kFdBytes = 72;       // CANFD_MTU
constexpr std::size_t kDataOffset = 8;

void put_u32_host(std::span<std::byte> out, std::uint32_t value) { std::memcpy(out.data(), &value, sizeof(value)); }

std::uint32_t get_u32_host(std::span<const std::byte> in) {
  std::uint32_t value = 0;
  std::memcpy(&value, in.data(), sizeof(value));
  return value;
}

}  // namespace

std::uint32_t CanFrame::wire_id() const {
  std::uint32_t word = id;
  if (extended) word |= kCanEffFlag;
  if (rtr) word |= kCanRtrFlag;
  if (error) word |= kCanErrFlag;
  return word;
}

bool is_valid_canfd_length(std::size_t len) {
  if (len <= 8) return true;
  switch (len) {
    case 12: case 16: case 20: case 24: case 32: case 48: case 64: return true;
    default: return false;
  }
}

Result<std::size_t> encode_wire_frame(const CanFrame& frame, std::span<std::byte> out) {
  const std::uint32_t mask = frame.extended || frame.error ? kCanEffMask : kCanSffMask;
  if ((frame.id & ~mask) != 0) return Error{"CAN id 0x" + std::to_string(frame.id) + " exceeds its identifier mask"};
  if (frame.fd) {
    if (frame.rtr) return Error{"a CAN FD frame cannot be a remote request"};
    if (!is_valid_canfd_length(frame.len)) return Error{"invalid CAN FD length " + std::to_string(frame.len)};
    if (out.size() < kFdBytes) return Error{"output buffer smaller than struct canfd_frame"};
    std::memset(out.data(), 0, kFdBytes);
    put_u32_host(out, frame.wire_id());
    out[4] = static_cast<std::byte>(frame.len);
    out[5] = static_cast<std::byte>(frame.fd_flags & (kCanFdBrs | kCanFdEsi));
    std::memcpy(out.data() + kDataOffset, frame.data.data(), frame.len);
    return kFdBytes;
  }
  if (frame.len > kCanMaxData) return Error{"classic CAN length " + std::to_string(frame.len) + " > 8"};
  if (frame.raw_dlc != 0 && (frame.raw_dlc < 9 || frame.raw_dlc > 15 || frame.len != 8)) {
    return Error{"raw DLC " + std::to_string(frame.raw_dlc) + " needs len 8 and a value 9..15"};
  }
  if (out.size() < kClassicBytes) return Error{"output buffer smaller than struct can_frame"};
  std::memset(out.data(), 0, kClassicBytes);
  put_u32_host(out, frame.wire_id());
  out[4] = static_cast<std::byte>(frame.len);
  out[7] = static_cast<std::byte>(frame.raw_dlc);
  if (!frame.rtr) std::memcpy(out.data() + kDataOffset, frame.data.data(), frame.len);
  return kClassicBytes;
}

Result<CanFrame> decode_wire_frame(std::span<const std::byte> bytes) {
  if (bytes.size() != kClassicBytes && bytes.size() != kFdBytes) {
    return Error{"CAN wire frame of " + std::to_string(bytes.size()) + " bytes (expected 16 or 72)"};
  }
  CanFrame frame;
  const std::uint32_t word = get_u32_host(bytes);
  frame.extended = (word & kCanEffFlag) != 0;
  frame.rtr = (word & kCanRtrFlag) != 0;
  frame.error = (word & kCanErrFlag) != 0;
  frame.id = word & kCanEffMask;
  if (!frame.extended && !frame.error && (frame.id & ~kCanSffMask) != 0) {
    return Error{"standard CAN id with bits above 0x7FF"};
  }
  frame.len = static_cast<std::uint8_t>(bytes[4]);
  if (bytes.size() == kFdBytes) {
    frame.fd = true;
    if (frame.rtr) return Error{"CAN FD frame with the RTR flag"};
    if (!is_valid_canfd_length(frame.len)) return Error{"invalid CAN FD length " + std::to_string(frame.len)};
    frame.fd_flags = static_cast<std::uint8_t>(static_cast<std::uint8_t>(bytes[5]) & (kCanFdBrs | kCanFdEsi));
  } else {
    if (frame.len > kCanMaxData) return Error{"classic CAN length " + std::to_string(frame.len) + " > 8"};
    const auto dlc = static_cast<std::uint8_t>(bytes[7]);
    if (frame.len == 8 && dlc >= 9 && dlc <= 15) frame.raw_dlc = dlc;
  }
  if (!frame.rtr) std::memcpy(frame.data.data(), bytes.data() + kDataOffset, frame.len);
  return frame;
}

}  // namespace cairn::drivers
