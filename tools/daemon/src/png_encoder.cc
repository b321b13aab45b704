#include "cairn/daemon/png_encoder.h"

#include <zlib.h>

#include <cstring>
#include <string>

#include "cairn/core/crc32.h"

namespace cairn::daemon {
namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kChunkOverhead = 12;  // length, type, CRC

std::uint8_t* put_be32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
  return p + 4;
}

// Writes length and type at `chunk`; returns where the data goes.
std::uint8_t* start_chunk(std::uint8_t* chunk, std::uint32_t length, const char (&type)[5]) {
  put_be32(chunk, length);
  std::memcpy(chunk + 4, type, 4);
  return chunk + 8;
}

// Writes the CRC (over type and data) behind the data; returns the end of the chunk.
std::uint8_t* finish_chunk(std::uint8_t* chunk, std::uint32_t length) {
  const std::span<const std::uint8_t> covered(chunk + 4, 4 + std::size_t{length});
  return put_be32(chunk + 8 + length, crc32_ieee(std::as_bytes(covered)));
}

}  // namespace

Result<void> encode_png(const PngImage& image, int zlib_level, std::vector<std::uint8_t>& scratch,
                        std::vector<std::uint8_t>& out) {
  constexpr std::uint32_t kMaxDimension = 0x7FFFFFFFU;  // PNG spec limit
  if (image.width == 0 || image.height == 0 || image.width > kMaxDimension || image.height > kMaxDimension) {
    return Error{"PNG: image size " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                 " is not encodable"};
  }
  const std::size_t channels = image.color == PngColor::kRgb8 ? 3 : 1;
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * channels;
  if (image.pixels.size() / image.height < row_bytes) {
    return Error{"PNG: " + std::to_string(image.pixels.size()) + " pixel bytes for a " + std::to_string(image.width) +
                 "x" + std::to_string(image.height) + " image"};
  }
  // Filter type 1 (Sub) on every row: each byte minus the same channel of the pixel to its left. Camera
  // images are smooth along rows, so deflate finds far more repeats in the differences (and Sub is one
  // subtraction per byte, unlike Paeth).
  scratch.resize((row_bytes + 1) * image.height);
  for (std::uint32_t y = 0; y < image.height; ++y) {
    std::uint8_t* row = scratch.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    const std::uint8_t* src = image.pixels.data() + static_cast<std::size_t>(y) * row_bytes;
    row[0] = 1;
    std::memcpy(row + 1, src, channels);
    for (std::size_t i = channels; i < row_bytes; ++i) {
      row[1 + i] = static_cast<std::uint8_t>(src[i] - src[i - channels]);
    }
  }

  const uLong bound = compressBound(static_cast<uLong>(scratch.size()));
  if (bound > 0x7FFFFFFFUL) return Error{"PNG: image too large for one IDAT chunk"};
  // Sized up front and written in place (IDAT at its worst-case size, then trimmed).
  out.resize(sizeof(kSignature) + (kChunkOverhead + 13) + (kChunkOverhead + bound) + kChunkOverhead);
  std::uint8_t* p = out.data();
  std::memcpy(p, kSignature, sizeof(kSignature));
  std::uint8_t* chunk = p + sizeof(kSignature);
  std::uint8_t* d = start_chunk(chunk, 13, "IHDR");
  d = put_be32(d, image.width);
  d = put_be32(d, image.height);
  d[0] = 8;                                        // bit depth
  d[1] = static_cast<std::uint8_t>(image.color);  // colour type
  d[2] = 0;                                        // compression: deflate
  d[3] = 0;                                        // filter method 0
  d[4] = 0;                                        // no interlace
  chunk = finish_chunk(chunk, 13);

  d = start_chunk(chunk, 0, "IDAT");
  uLongf compressed = bound;
  const int z = compress2(d, &compressed, scratch.data(), static_cast<uLong>(scratch.size()), zlib_level);
  if (z != Z_OK) return Error{"PNG: zlib compress2 failed (" + std::to_string(z) + ")"};
  const auto idat_length = static_cast<std::uint32_t>(compressed);
  put_be32(chunk, idat_length);
  chunk = finish_chunk(chunk, idat_length);

  start_chunk(chunk, 0, "IEND");
  chunk = finish_chunk(chunk, 0);
  out.resize(static_cast<std::size_t>(chunk - out.data()));
  return {};
}

}  // namespace cairn::daemon
