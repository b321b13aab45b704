#pragma once
// Packed YUYV 4:2:2 frames (V4L2_PIX_FMT_YUYV, protocols.md §6.3): each pixel pair is Y0 U Y1 V, rows
// are bytes_per_line apart (≥ 2·width, possibly padded). Pure functions: no allocation, never throw.

#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers {

enum class YuyvDefect : std::uint8_t {
  kNone = 0,
  kZeroSize,        // width or height is 0
  kOddWidth,        // YUYV needs an even width (pixels come in pairs)
  kStrideTooSmall,  // bytes_per_line < 2·width
  kTooLarge,        // bytes_per_line·height does not fit the address space
  kTruncated,       // fewer payload bytes than bytes_per_line·height
};

const char* to_string(YuyvDefect defect);

struct YuyvLayout {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t bytes_per_line = 0;
};

// Checks that `payload_bytes` holds a full frame of `layout`. Extra bytes (a driver's sizeimage larger
// than bytes_per_line·height) are allowed.
YuyvDefect check_yuyv_frame(const YuyvLayout& layout, std::size_t payload_bytes);

// Luma plane (width·height bytes, tightly packed) of a YUYV frame. Returns the check's defect and
// leaves `gray` untouched unless kNone; gray.size() must be ≥ width·height (else kTruncated).
YuyvDefect yuyv_to_gray(const YuyvLayout& layout, std::span<const std::byte> yuyv, std::span<std::uint8_t> gray);

// Interleaved RGB (3·width·height bytes) with the BT.601 limited-range matrix of protocols.md §6.3
// (R = 1.164C + 1.596E, G = 1.164C − 0.392D − 0.813E, B = 1.164C + 2.017D) in 16.16 fixed point.
YuyvDefect yuyv_to_rgb(const YuyvLayout& layout, std::span<const std::byte> yuyv, std::span<std::uint8_t> rgb);

}  // namespace cairn::drivers
