#pragma once
// The SetOutputConfiguration / OutputConfiguration payload (MID 0xC0 / 0xC1, protocols.md §3.6):
// up to 32 entries of `u16 BE XDI (with precision/coordinate bits) | u16 BE rate in Hz`, 0xFFFF = in
// every message ("max").

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace cairn::drivers {

inline constexpr std::uint16_t kXsensRateEveryMessage = 0xFFFF;
inline constexpr std::size_t kXsensMaxOutputEntries = 32;

struct XsensOutputEntry {
  std::uint16_t xdi = 0;
  std::uint16_t rate_hz = 0;  // kXsensRateEveryMessage = max
  bool operator==(const XsensOutputEntry&) const = default;
};

// Payload bytes for the entries (4 per entry). Empty input encodes the "disable all output" entry
// (0x0000, 0) as the device expects.
std::vector<std::byte> encode_xsens_output_configuration(std::span<const XsensOutputEntry> entries);

// Entries of a payload; nullopt when its size is not a multiple of 4 or exceeds 32 entries.
std::optional<std::vector<XsensOutputEntry>> parse_xsens_output_configuration(std::span<const std::byte> payload);

}  // namespace cairn::drivers
