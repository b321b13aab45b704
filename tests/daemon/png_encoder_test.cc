// The PNG writer of the camera topics, checked by reading its output back independently: chunk layout
// and lengths, CRCs with zlib's crc32 (not cairn's), the IDAT stream inflated by zlib, each row
// unfiltered (PNG filter types None and Sub) and every pixel compared.

#include "cairn/daemon/png_encoder.h"

#include <zlib.h>

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cairn::daemon {
namespace {

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
}

struct Chunk {
  std::string type;
  std::vector<std::uint8_t> data;
};

// Parses a PNG into its chunks, failing the test on a bad signature, length or CRC.
std::vector<Chunk> read_chunks(const std::vector<std::uint8_t>& png) {
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<Chunk> chunks;
  if (png.size() < 8 || !std::equal(std::begin(signature), std::end(signature), png.begin())) {
    ADD_FAILURE() << "no PNG signature";
    return chunks;
  }
  std::size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const std::uint32_t length = be32(png, pos);
    if (pos + 12 + length > png.size()) {
      ADD_FAILURE() << "chunk at " << pos << " runs past the end";
      return chunks;
    }
    Chunk c;
    const auto at = [&png](std::size_t i) { return png.begin() + static_cast<std::ptrdiff_t>(i); };
    c.type.assign(at(pos + 4), at(pos + 8));
    c.data.assign(at(pos + 8), at(pos + 8 + length));
    const uLong crc = crc32(0L, png.data() + pos + 4, static_cast<uInt>(4 + length));
    EXPECT_EQ(crc, be32(png, pos + 8 + length)) << "CRC of chunk " << c.type;
    chunks.push_back(std::move(c));
    pos += 12 + length;
  }
  EXPECT_EQ(pos, png.size()) << "bytes after the last chunk";
  return chunks;
}

std::vector<std::uint8_t> inflate_all(const std::vector<std::uint8_t>& z, std::size_t expected) {
  std::vector<std::uint8_t> out(expected + 16);
  uLongf n = static_cast<uLongf>(out.size());
  EXPECT_EQ(uncompress(out.data(), &n, z.data(), static_cast<uLong>(z.size())), Z_OK);
  out.resize(n);
  return out;
}

// Undoes PNG filter types 0 (None) and 1 (Sub) of one row in place; false for any other type.
bool unfilter_row(std::uint8_t type, std::uint8_t* row, std::size_t bytes, std::size_t bytes_per_pixel) {
  if (type == 0) return true;
  if (type != 1) return false;
  for (std::size_t i = bytes_per_pixel; i < bytes; ++i) {
    row[i] = static_cast<std::uint8_t>(row[i] + row[i - bytes_per_pixel]);
  }
  return true;
}

std::vector<std::uint8_t> pattern(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>((i * 37 + i / 7) & 0xFF);
  return v;
}

void expect_decodes_to(const std::vector<std::uint8_t>& png, std::uint32_t w, std::uint32_t h, std::uint8_t color,
                       std::size_t channels, const std::vector<std::uint8_t>& pixels) {
  const std::vector<Chunk> chunks = read_chunks(png);
  ASSERT_EQ(chunks.size(), 3U);
  EXPECT_EQ(chunks[0].type, "IHDR");
  EXPECT_EQ(chunks[1].type, "IDAT");
  EXPECT_EQ(chunks[2].type, "IEND");
  EXPECT_TRUE(chunks[2].data.empty());
  ASSERT_EQ(chunks[0].data.size(), 13U);
  EXPECT_EQ(be32(chunks[0].data, 0), w);
  EXPECT_EQ(be32(chunks[0].data, 4), h);
  EXPECT_EQ(chunks[0].data[8], 8);  // bit depth
  EXPECT_EQ(chunks[0].data[9], color);
  EXPECT_EQ(chunks[0].data[10], 0);
  EXPECT_EQ(chunks[0].data[11], 0);
  EXPECT_EQ(chunks[0].data[12], 0);
  const std::size_t row = w * channels;
  std::vector<std::uint8_t> raw = inflate_all(chunks[1].data, (row + 1) * h);
  ASSERT_EQ(raw.size(), (row + 1) * h);
  for (std::uint32_t y = 0; y < h; ++y) {
    ASSERT_TRUE(unfilter_row(raw[y * (row + 1)], raw.data() + y * (row + 1) + 1, row, channels))
        << "filter type " << int{raw[y * (row + 1)]} << " of row " << y;
    for (std::size_t x = 0; x < row; ++x) {
      ASSERT_EQ(raw[y * (row + 1) + 1 + x], pixels[y * row + x]) << "row " << y << " byte " << x;
    }
  }
}

TEST(PngEncoder, RgbImageReadsBackPixelForPixel) {
  const std::uint32_t w = 37, h = 11;
  const std::vector<std::uint8_t> pixels = pattern(w * h * 3);
  std::vector<std::uint8_t> scratch, png;
  ASSERT_TRUE(encode_png({w, h, PngColor::kRgb8, pixels}, 1, scratch, png).ok());
  expect_decodes_to(png, w, h, 2, 3, pixels);
}

TEST(PngEncoder, GrayImageAndBuffersReusedAcrossCalls) {
  std::vector<std::uint8_t> scratch, png;
  const std::vector<std::uint8_t> big = pattern(64 * 48 * 3);
  ASSERT_TRUE(encode_png({64, 48, PngColor::kRgb8, big}, 6, scratch, png).ok());
  const std::vector<std::uint8_t> gray = pattern(5 * 3);
  ASSERT_TRUE(encode_png({5, 3, PngColor::kGray8, gray}, 9, scratch, png).ok());  // smaller after larger
  expect_decodes_to(png, 5, 3, 0, 1, gray);
}

TEST(PngEncoder, RejectsEmptyOrShortImages) {
  std::vector<std::uint8_t> scratch, png;
  const std::vector<std::uint8_t> pixels = pattern(10 * 10 * 3);
  EXPECT_FALSE(encode_png({0, 10, PngColor::kRgb8, pixels}, 1, scratch, png).ok());
  EXPECT_FALSE(encode_png({10, 0, PngColor::kRgb8, pixels}, 1, scratch, png).ok());
  const Result<void> r = encode_png({10, 11, PngColor::kRgb8, pixels}, 1, scratch, png);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("pixel bytes"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace cairn::daemon
