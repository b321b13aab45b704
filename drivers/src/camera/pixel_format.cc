#include "cairn/drivers/camera/pixel_format.h"

#include <algorithm>
#include <cctype>

namespace cairn::drivers {

std::optional<std::uint32_t> parse_capture_pixel_format(std::string_view name) {
  std::string upper(name);
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](char c) { return static_cast<char>(std::toupper(static_cast<unsigned char>(c))); });
  if (upper == "YUYV") return kFourccYuyv;
  if (upper == "MJPG" || upper == "MJPEG") return kFourccMjpeg;
  return std::nullopt;
}

std::string fourcc_to_string(std::uint32_t fourcc) {
  std::string s(4, '?');
  for (std::size_t i = 0; i < 4; ++i) {
    const auto c = static_cast<unsigned char>((fourcc >> (8 * i)) & 0xFFU);
    if (c >= 0x20 && c < 0x7F) s[i] = static_cast<char>(c);
  }
  return s;
}

}  // namespace cairn::drivers
