// libFuzzer target: the candump -L stream splitter. The first byte picks a chunk size; the rest is the
// stream. Fed in those chunks and fed whole, the splitter must deliver the same frames (line numbers
// and wire bytes) and the same counts, every wire frame 16 or 72 bytes, and never crash.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "cairn/drivers/can/candump_stream_splitter.h"

namespace {

struct Collected : cairn::drivers::CandumpStreamSink {
  std::vector<std::uint64_t> lines;
  std::vector<std::byte> wire;
  void on_frame(const cairn::drivers::CandumpStreamFrame& frame) override {
    if (frame.wire.size() != 16 && frame.wire.size() != 72) std::abort();
    lines.push_back(frame.line_number);
    wire.insert(wire.end(), frame.wire.begin(), frame.wire.end());
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64U;
  const bool fd_frames = (data[0] & 0x80U) != 0;
  const std::span<const std::byte> stream(reinterpret_cast<const std::byte*>(data + 1), size - 1);

  cairn::drivers::CandumpStreamSplitter whole({.fd_frames = fd_frames});
  cairn::drivers::CandumpStreamSplitter pieces({.fd_frames = fd_frames});
  Collected a, b;
  whole.feed(stream, a);
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    pieces.feed(stream.subspan(at, std::min(chunk, stream.size() - at)), b);
  }
  const auto& s = whole.stats();
  const auto& t = pieces.stats();
  if (a.lines != b.lines || a.wire != b.wire || s.frames != t.frames || s.lines != t.lines ||
      s.malformed_lines != t.malformed_lines || s.overlong_lines != t.overlong_lines || s.bytes != t.bytes ||
      s.frames != a.lines.size()) {
    std::abort();
  }
  return 0;
}
