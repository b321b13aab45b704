#pragma once
// Builds a small, fully valid baseline JPEG for tests: one grey component, every 8×8 block flat
// mid-grey (DC difference 0, then EOB), a one-entry Huffman table for each of DC and AC, and a COM
// segment carrying `comment` so frames of one test differ byte-wise. Any JPEG decoder reads it.

#include <cstdint>
#include <string>
#include <vector>

namespace cairn::testing {

inline std::vector<std::uint8_t> tiny_jpeg(std::uint16_t width, std::uint16_t height, const std::string& comment) {
  std::vector<std::uint8_t> j = {0xFF, 0xD8};
  const auto segment = [&j](std::uint8_t marker, const std::vector<std::uint8_t>& body) {
    const std::size_t length = body.size() + 2;
    j.insert(j.end(), {0xFF, marker, static_cast<std::uint8_t>(length >> 8), static_cast<std::uint8_t>(length)});
    j.insert(j.end(), body.begin(), body.end());
  };
  segment(0xFE, std::vector<std::uint8_t>(comment.begin(), comment.end()));  // COM
  // Sized up front: GCC 12 reports a false -Warray-bounds for insert(n, value) after a short list.
  std::vector<std::uint8_t> dqt(65, 1);
  dqt[0] = 0x00;  // 8-bit table 0
  segment(0xDB, dqt);
  segment(0xC0, {8, static_cast<std::uint8_t>(height >> 8), static_cast<std::uint8_t>(height),
                 static_cast<std::uint8_t>(width >> 8), static_cast<std::uint8_t>(width), 1, 1, 0x11, 0});
  for (const std::uint8_t table_class : {0x00, 0x10}) {  // DC 0, AC 0: one code "0" for symbol 0
    std::vector<std::uint8_t> dht(18, 0);  // class, 16 code counts, one symbol (0)
    dht[0] = table_class;
    dht[1] = 1;
    segment(0xC4, dht);
  }
  segment(0xDA, {1, 1, 0x00, 0, 63, 0});
  // Two 0 bits per block (DC category 0, EOB), padded with 1 bits: never an FF byte.
  const std::size_t blocks = static_cast<std::size_t>((width + 7) / 8) * ((height + 7) / 8);
  const std::size_t bits = 2 * blocks;
  std::vector<std::uint8_t> scan((bits + 7) / 8, 0x00);
  if (bits % 8 != 0 && !scan.empty()) scan.back() = static_cast<std::uint8_t>(0xFF >> (bits % 8));
  j.insert(j.end(), scan.begin(), scan.end());
  j.insert(j.end(), {0xFF, 0xD9});
  return j;
}

}  // namespace cairn::testing
