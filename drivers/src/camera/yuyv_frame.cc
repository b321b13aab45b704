#include "cairn/drivers/camera/yuyv_frame.h"

#include <algorithm>
#include <limits>

namespace cairn::drivers {
namespace {

// BT.601 limited-range coefficients × 65536, rounded.
constexpr std::int32_t kY = 76284;    // 1.164
constexpr std::int32_t kRv = 104595;  // 1.596
constexpr std::int32_t kGu = 25690;   // 0.392
constexpr std::int32_t kGv = 53281;   // 0.813
constexpr std::int32_t kBu = 132186;  // 2.017

std::uint8_t clamp_fixed(std::int32_t v) {
  return static_cast<std::uint8_t>(std::clamp((v + 32768) >> 16, 0, 255));
}

std::uint8_t at(std::span<const std::byte> b, std::size_t i) { return static_cast<std::uint8_t>(b[i]); }

}  // namespace

const char* to_string(YuyvDefect defect) {
  switch (defect) {
    case YuyvDefect::kNone: return "ok";
    case YuyvDefect::kZeroSize: return "zero width or height";
    case YuyvDefect::kOddWidth: return "odd width (YUYV pixels come in pairs)";
    case YuyvDefect::kStrideTooSmall: return "bytes_per_line smaller than 2 x width";
    case YuyvDefect::kTooLarge: return "frame size overflows";
    case YuyvDefect::kTruncated: return "fewer bytes than bytes_per_line x height";
  }
  return "unknown defect";
}

YuyvDefect check_yuyv_frame(const YuyvLayout& layout, std::size_t payload_bytes) {
  if (layout.width == 0 || layout.height == 0) return YuyvDefect::kZeroSize;
  if (layout.width % 2 != 0) return YuyvDefect::kOddWidth;
  if (static_cast<std::uint64_t>(layout.bytes_per_line) < 2ULL * layout.width) return YuyvDefect::kStrideTooSmall;
  const std::uint64_t needed = static_cast<std::uint64_t>(layout.bytes_per_line) * layout.height;
  if (needed > std::numeric_limits<std::size_t>::max()) return YuyvDefect::kTooLarge;
  if (payload_bytes < needed) return YuyvDefect::kTruncated;
  return YuyvDefect::kNone;
}

YuyvDefect yuyv_to_gray(const YuyvLayout& layout, std::span<const std::byte> yuyv, std::span<std::uint8_t> gray) {
  const YuyvDefect d = check_yuyv_frame(layout, yuyv.size());
  if (d != YuyvDefect::kNone) return d;
  if (gray.size() / layout.width < layout.height) return YuyvDefect::kTruncated;
  std::size_t out = 0;
  for (std::size_t row = 0; row < layout.height; ++row) {
    const std::size_t base = row * layout.bytes_per_line;
    for (std::size_t x = 0; x < layout.width; ++x) gray[out++] = at(yuyv, base + 2 * x);
  }
  return YuyvDefect::kNone;
}

YuyvDefect yuyv_to_rgb(const YuyvLayout& layout, std::span<const std::byte> yuyv, std::span<std::uint8_t> rgb) {
  const YuyvDefect d = check_yuyv_frame(layout, yuyv.size());
  if (d != YuyvDefect::kNone) return d;
  if (rgb.size() / 3 / layout.width < layout.height) return YuyvDefect::kTruncated;
  std::size_t out = 0;
  for (std::size_t row = 0; row < layout.height; ++row) {
    const std::size_t base = row * layout.bytes_per_line;
    for (std::size_t pair = 0; pair < layout.width / 2; ++pair) {
      const std::size_t p = base + 4 * pair;
      const std::int32_t du = static_cast<std::int32_t>(at(yuyv, p + 1)) - 128;
      const std::int32_t dv = static_cast<std::int32_t>(at(yuyv, p + 3)) - 128;
      const std::int32_t r_off = kRv * dv;
      const std::int32_t g_off = -kGu * du - kGv * dv;
      const std::int32_t b_off = kBu * du;
      for (std::size_t k = 0; k < 2; ++k) {
        const std::int32_t c = kY * (static_cast<std::int32_t>(at(yuyv, p + 2 * k)) - 16);
        rgb[out++] = clamp_fixed(c + r_off);
        rgb[out++] = clamp_fixed(c + g_off);
        rgb[out++] = clamp_fixed(c + b_off);
      }
    }
  }
  return YuyvDefect::kNone;
}

}  // namespace cairn::drivers
