#pragma once
// Shared helpers of the Xsens tests: real-capture paths, hex and file reading, a frame collector, and
// an MTData2 payload builder that encodes values the way an MTi does (big-endian, per precision).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_mtdata2.h"

namespace cairn::drivers::xsens_test {

inline std::filesystem::path einride_dir() {
  return std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "xsens-mtdata2-einride";
}

inline std::vector<std::byte> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

inline std::vector<std::byte> from_hex(const std::string& hex) {
  std::vector<std::byte> out;
  int nibble = -1;
  for (const char c : hex) {
    int v = -1;
    if (c >= '0' && c <= '9') v = c - '0';
    if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
    if (v < 0) continue;  // spaces, separators
    if (nibble < 0) {
      nibble = v;
    } else {
      out.push_back(static_cast<std::byte>(nibble * 16 + v));
      nibble = -1;
    }
  }
  return out;
}

inline std::string to_hex(std::span<const std::byte> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (const std::byte b : bytes) {
    s += kDigits[static_cast<unsigned>(b) >> 4];
    s += kDigits[static_cast<unsigned>(b) & 0xF];
  }
  return s;
}

struct CollectedFrame {
  std::uint8_t bus_id = 0;
  std::uint8_t mid = 0;
  std::vector<std::byte> payload;
  std::vector<std::byte> bytes;
  std::uint64_t stream_offset = 0;
  bool operator==(const CollectedFrame&) const = default;
};

class FrameCollector : public XbusFrameSink {
 public:
  void on_frame(const XbusFrame& f) override {
    frames.push_back(CollectedFrame{f.bus_id, f.mid, {f.payload.begin(), f.payload.end()},
                                    {f.bytes.begin(), f.bytes.end()}, f.stream_offset});
  }
  void on_rejection(const XbusRejection& r) override { rejections.push_back(r); }
  std::vector<CollectedFrame> frames;
  std::vector<XbusRejection> rejections;
};

// Builds an MTData2 payload packet by packet.
class MtData2Builder {
 public:
  MtData2Builder& raw(std::uint16_t xdi, const std::vector<std::byte>& value) {
    put_u16(xdi);
    bytes_.push_back(static_cast<std::byte>(value.size()));
    bytes_.insert(bytes_.end(), value.begin(), value.end());
    return *this;
  }
  MtData2Builder& real(std::uint16_t xdi, const std::vector<double>& values) {
    std::vector<std::byte> v;
    for (const double x : values) append_real(v, x, xsens_precision(xdi));
    return raw(xdi, v);
  }
  MtData2Builder& u8(std::uint16_t xdi, std::uint8_t x) { return raw(xdi, {static_cast<std::byte>(x)}); }
  MtData2Builder& u16(std::uint16_t xdi, std::uint16_t x) { return raw(xdi, be(x, 2)); }
  MtData2Builder& u32(std::uint16_t xdi, std::uint32_t x) { return raw(xdi, be(x, 4)); }
  const std::vector<std::byte>& bytes() const { return bytes_; }

  static std::vector<std::byte> be(std::uint64_t x, int n) {
    std::vector<std::byte> v;
    for (int i = n - 1; i >= 0; --i) v.push_back(static_cast<std::byte>((x >> (8 * i)) & 0xFF));
    return v;
  }
  static void append_real(std::vector<std::byte>& v, double x, XsensPrecision p) {
    std::vector<std::byte> e;
    switch (p) {
      case XsensPrecision::kFloat32: {
        std::uint32_t u = 0;
        const float f = static_cast<float>(x);
        std::memcpy(&u, &f, 4);
        e = be(u, 4);
        break;
      }
      case XsensPrecision::kFp1220:
        e = be(static_cast<std::uint32_t>(static_cast<std::int32_t>(std::llround(x * 1048576.0))), 4);
        break;
      case XsensPrecision::kFp1632: {
        const auto fixed = static_cast<std::uint64_t>(std::llround(x * 4294967296.0));
        e = be(fixed & 0xFFFFFFFFULL, 4);  // fractional part first,
        const auto whole = be((fixed >> 32) & 0xFFFF, 2);  // then the integer part
        e.insert(e.end(), whole.begin(), whole.end());
        break;
      }
      case XsensPrecision::kFloat64: {
        std::uint64_t u = 0;
        std::memcpy(&u, &x, 8);
        e = be(u, 8);
        break;
      }
    }
    v.insert(v.end(), e.begin(), e.end());
  }

 private:
  void put_u16(std::uint16_t x) {
    bytes_.push_back(static_cast<std::byte>(x >> 8));
    bytes_.push_back(static_cast<std::byte>(x & 0xFF));
  }
  std::vector<std::byte> bytes_;
};

}  // namespace cairn::drivers::xsens_test
