#include "cairn/drivers/xsens/xsens_output_configuration.h"

#include "xsens_be_bytes.h"

namespace cairn::drivers {

std::vector<std::byte> encode_xsens_output_configuration(std::span<const XsensOutputEntry> entries) {
  if (entries.empty()) return std::vector<std::byte>(4, std::byte{0});
  std::vector<std::byte> payload(entries.size() * 4);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    xsens_detail::write_u16be(payload, 4 * i, entries[i].xdi);
    xsens_detail::write_u16be(payload, 4 * i + 2, entries[i].rate_hz);
  }
  return payload;
}

std::optional<std::vector<XsensOutputEntry>> parse_xsens_output_configuration(std::span<const std::byte> payload) {
  if (payload.size() % 4 != 0 || payload.size() / 4 > kXsensMaxOutputEntries) return std::nullopt;
  std::vector<XsensOutputEntry> entries(payload.size() / 4);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    entries[i].xdi = xsens_detail::read_u16be(payload, 4 * i);
    entries[i].rate_hz = xsens_detail::read_u16be(payload, 4 * i + 2);
  }
  return entries;
}

}  // namespace cairn::drivers
