#pragma once
// V4L2 pixel formats cairn captures (protocols.md §6.3): packed YUYV 4:2:2 and MJPEG (one JPEG per
// buffer, recorded as-is). FourCC codes are the little-endian packing of the four characters, as in
// <linux/videodev2.h> v4l2_fourcc().

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace cairn::drivers {

constexpr std::uint32_t make_fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24);
}

inline constexpr std::uint32_t kFourccYuyv = make_fourcc('Y', 'U', 'Y', 'V');  // 0x56595559
inline constexpr std::uint32_t kFourccMjpeg = make_fourcc('M', 'J', 'P', 'G');  // 0x47504A4D

// "YUYV" → kFourccYuyv; "MJPG" or "MJPEG" (any case) → kFourccMjpeg; nullopt for anything else.
std::optional<std::uint32_t> parse_capture_pixel_format(std::string_view name);

// The four characters of a code, non-printable bytes as '?' ("YUYV", "MJPG").
std::string fourcc_to_string(std::uint32_t fourcc);

}  // namespace cairn::drivers
