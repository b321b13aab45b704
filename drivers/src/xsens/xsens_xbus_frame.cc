#include "cairn/drivers/xsens/xsens_xbus_frame.h"

namespace cairn::drivers {
namespace {

std::uint8_t length_bytes_sum(std::size_t payload_size) {
  if (payload_size <= kXbusMaxStandardPayload) return static_cast<std::uint8_t>(payload_size);
  return static_cast<std::uint8_t>(kXbusExtendedLengthMarker + ((payload_size >> 8) & 0xFF) + (payload_size & 0xFF));
}

}  // namespace

std::uint8_t xbus_checksum(std::uint8_t bus_id, std::uint8_t mid, std::span<const std::byte> payload) {
  unsigned sum = static_cast<unsigned>(bus_id) + mid + length_bytes_sum(payload.size());
  for (const std::byte b : payload) sum += static_cast<unsigned>(b);
  return static_cast<std::uint8_t>((0x100 - (sum & 0xFF)) & 0xFF);
}

std::size_t xbus_frame_size(std::size_t payload_size) {
  return (payload_size <= kXbusMaxStandardPayload ? 4U : 6U) + payload_size + 1U;
}

std::size_t encode_xbus_frame(std::uint8_t mid, std::span<const std::byte> payload, std::span<std::byte> out,
                              std::uint8_t bus_id) {
  if (payload.size() > kXbusMaxExtendedPayload) return 0;
  const std::size_t size = xbus_frame_size(payload.size());
  if (out.size() < size) return 0;
  std::size_t i = 0;
  out[i++] = std::byte{kXbusPreamble};
  out[i++] = std::byte{bus_id};
  out[i++] = std::byte{mid};
  if (payload.size() <= kXbusMaxStandardPayload) {
    out[i++] = static_cast<std::byte>(payload.size());
  } else {
    out[i++] = std::byte{kXbusExtendedLengthMarker};
    out[i++] = static_cast<std::byte>((payload.size() >> 8) & 0xFF);
    out[i++] = static_cast<std::byte>(payload.size() & 0xFF);
  }
  for (const std::byte b : payload) out[i++] = b;
  out[i++] = std::byte{xbus_checksum(bus_id, mid, payload)};
  return i;
}

std::vector<std::byte> make_xbus_frame(std::uint8_t mid, std::span<const std::byte> payload, std::uint8_t bus_id) {
  if (payload.size() > kXbusMaxExtendedPayload) return {};
  std::vector<std::byte> frame(xbus_frame_size(payload.size()));
  encode_xbus_frame(mid, payload, frame, bus_id);
  return frame;
}

}  // namespace cairn::drivers
