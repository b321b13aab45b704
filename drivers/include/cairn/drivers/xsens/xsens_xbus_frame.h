#pragma once
// Xbus / MT binary message framing (protocols.md §3.2): PRE 0xFA, BID, MID, LEN (0xFF → 2-byte BE
// extended length 255…2048), DATA, CS with (BID + MID + LEN [+ ext] + Σ DATA + CS) ≡ 0 mod 256.
// Message identifiers of the messages cairn sends or interprets (§3.3; a reply is MID + 1).
// Pure functions, no allocation except make_xbus_frame().

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace cairn::drivers {

inline constexpr std::uint8_t kXbusPreamble = 0xFA;
inline constexpr std::uint8_t kXbusMasterBusId = 0xFF;        // every MTi message, including MTData2
inline constexpr std::uint8_t kXbusExtendedLengthMarker = 0xFF;
inline constexpr std::size_t kXbusMaxStandardPayload = 254;
inline constexpr std::size_t kXbusMinExtendedPayload = 255;
inline constexpr std::size_t kXbusMaxExtendedPayload = 2048;
// Header (PRE BID MID LEN ext-len) + data + CS of the largest frame.
inline constexpr std::size_t kXbusMaxFrameBytes = 6 + kXbusMaxExtendedPayload + 1;

namespace xbus_mid {
inline constexpr std::uint8_t kReqDeviceId = 0x00;
inline constexpr std::uint8_t kGoToMeasurement = 0x10;
inline constexpr std::uint8_t kGoToMeasurementAck = 0x11;
inline constexpr std::uint8_t kGoToConfig = 0x30;
inline constexpr std::uint8_t kGoToConfigAck = 0x31;
inline constexpr std::uint8_t kMtData2 = 0x36;
inline constexpr std::uint8_t kWakeUp = 0x3E;
inline constexpr std::uint8_t kWakeUpAck = 0x3F;
inline constexpr std::uint8_t kReset = 0x40;
inline constexpr std::uint8_t kError = 0x42;
inline constexpr std::uint8_t kSetOutputConfiguration = 0xC0;
inline constexpr std::uint8_t kOutputConfiguration = 0xC1;
}  // namespace xbus_mid

// One complete, checksum-verified frame. Non-owning: valid only during the callback that delivers it.
struct XbusFrame {
  std::uint8_t bus_id = kXbusMasterBusId;
  std::uint8_t mid = 0;
  std::span<const std::byte> payload;  // DATA only
  std::span<const std::byte> bytes;    // the whole frame, PRE … CS
  std::uint64_t stream_offset = 0;     // offset of the preamble in the byte stream fed so far
};

// The checksum byte for a frame with these fields (the two's complement of their byte sum).
std::uint8_t xbus_checksum(std::uint8_t bus_id, std::uint8_t mid, std::span<const std::byte> payload);

// Size of the encoded frame for a payload of `payload_size` bytes (4 or 6 header bytes + data + CS).
std::size_t xbus_frame_size(std::size_t payload_size);

// Writes the frame into `out`; returns the bytes written, or 0 when the payload exceeds 2048 bytes or
// `out` is smaller than xbus_frame_size(payload.size()).
std::size_t encode_xbus_frame(std::uint8_t mid, std::span<const std::byte> payload, std::span<std::byte> out,
                              std::uint8_t bus_id = kXbusMasterBusId);

// Convenience for configuration code and tests: the encoded frame as a new vector (empty when the payload
// exceeds 2048 bytes).
std::vector<std::byte> make_xbus_frame(std::uint8_t mid, std::span<const std::byte> payload = {},
                                       std::uint8_t bus_id = kXbusMasterBusId);

}  // namespace cairn::drivers
