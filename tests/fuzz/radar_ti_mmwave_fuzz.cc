// libFuzzer target: the TI mmWave frame decoder on arbitrary bytes, and the stream parser on the same
// bytes cut into chunks whose sizes come from the input, must never crash, read out of bounds or
// return a frame that breaks its invariants.

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/radar/ti_mmwave_frame.h"
#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  TiMmwaveFrame frame;
  if (decode_ti_mmwave_frame(bytes, cairn::Time(), frame) == TiMmwaveFrameStatus::kOk &&
      frame.header.total_packet_length_bytes > size) {
    __builtin_trap();
  }
  TiMmwaveStreamParser parser;
  std::size_t off = 0;
  while (off < size) {
    const std::size_t n = std::min<std::size_t>(size - off, 1 + static_cast<std::size_t>(data[off]) % 64);
    parser.push(bytes.subspan(off, n), cairn::Time::from_ns(static_cast<std::int64_t>(off)));
    off += n;
    while (const TiMmwaveFrame* f = parser.next()) {
      if (!f->detections.detections.empty() && f->detections.detections.size() != f->header.num_detected_objects) {
        __builtin_trap();
      }
    }
  }
  if (parser.buffered_bytes() > TiMmwaveDecoderOptions{}.max_frame_bytes + 64) __builtin_trap();
  return 0;
}
