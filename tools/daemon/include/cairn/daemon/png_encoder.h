#pragma once
// A minimal PNG writer for camera images published as sensor_msgs/CompressedImage (format "png"): one
// IHDR, one IDAT (zlib stream, filter type Sub on every row), IEND; chunk CRCs are CRC-32/IEEE
// (cairn/core/crc32.h, the same polynomial PNG uses). 8-bit greyscale or RGB, no interlace, no
// ancillary chunks. Decoders (libpng, browsers, RViz2's image_transport "compressed" plugin via OpenCV)
// read it as a plain truecolour / greyscale image.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/core/result.h"

namespace cairn::daemon {

enum class PngColor : std::uint8_t { kGray8 = 0, kRgb8 = 2 };  // the PNG colour type numbers

struct PngImage {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  PngColor color = PngColor::kRgb8;
  std::span<const std::uint8_t> pixels;  // rows packed tightly: width · channels bytes each
};

// Replaces `out` with the PNG file. `scratch` holds the filtered rows between calls (its capacity is
// reused, as is out's: no allocation once both reached the steady frame size). zlib_level 0..9
// (1: fastest, what a 5 Hz outlet wants). Error on a zero or > 2^31−1 dimension, too few pixel bytes or
// a zlib failure; never throws.
Result<void> encode_png(const PngImage& image, int zlib_level, std::vector<std::uint8_t>& scratch,
                        std::vector<std::uint8_t>& out);

}  // namespace cairn::daemon
