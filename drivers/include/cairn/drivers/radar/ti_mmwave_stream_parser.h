#pragma once
// Reassembles TI mmWave output frames (ti_mmwave_frame.h) from the data-UART byte stream, which
// arrives in arbitrary read() chunks (StreamKind::kSerial) and may contain garbage, partial frames
// (bytes lost by the UART) and corrupt lengths. protocols.md §5.2 parsing rules: search the magic
// word, read the header, wait for totalPacketLen bytes, iterate the TLVs.
//
// Robustness: bytes before a magic word are counted as garbage; a frame whose claimed length
// contains another magic word is treated as truncated and parsing resumes at that magic word; a
// frame the decoder rejects is counted by reason and the search resumes one byte after its magic
// word. Memory is bounded: the buffer never holds more than max_frame_bytes + one chunk.
//
// Timing: the UART carries no device time. A frame is stamped with the host time its first byte
// arrived, estimated as (receive time of the chunk holding the frame's last byte) − (bytes from the
// frame start to that chunk's end) × 10 / baud (8N1 = 10 bits per byte). With baud_rate 0 the
// chunk receive time is used as is.
//
// Threading: one instance per stream, used from one thread. No I/O, no exceptions on data.

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/drivers/radar/ti_mmwave_frame.h"

namespace cairn::drivers {

struct TiMmwaveStreamOptions {
  TiMmwaveDecoderOptions decoder;
  int baud_rate = 921600;  // data-port line speed, for the transfer-time correction (0 = none)
};

struct TiMmwaveStreamCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t frames = 0;            // frames decoded and returned
  std::uint64_t garbage_bytes = 0;     // bytes outside any accepted frame
  std::uint64_t truncated_frames = 0;  // a new magic word appeared inside a frame's claimed length
  std::uint64_t frame_number_gaps = 0; // times frameNumber did not follow the previous one by 1
  std::uint64_t missed_frames = 0;     // sum of the gap sizes (frames the device sent but we lost)
  std::array<std::uint64_t, kTiMmwaveFrameStatusCount> rejected{};  // by TiMmwaveFrameStatus

  std::uint64_t total_rejected() const;
};

class TiMmwaveStreamParser {
 public:
  explicit TiMmwaveStreamParser(TiMmwaveStreamOptions options = {});

  // Appends one received chunk. Does not decode; call next() until it returns nullptr.
  void push(std::span<const std::byte> chunk, Time receive_time);

  // Returns the next complete, valid frame, or nullptr when more bytes are needed. The frame is
  // owned by the parser and valid until the next call to push() or next().
  const TiMmwaveFrame* next();

  // Bytes held waiting for the rest of a frame (or the tail that may begin a magic word).
  std::size_t buffered_bytes() const { return buffer_.size() - start_; }
  const TiMmwaveStreamCounters& counters() const { return counters_; }

 private:
  struct Chunk {
    std::uint64_t end_offset;  // absolute stream offset one past the chunk's last byte
    Time receive_time;
  };
  void discard(std::size_t n, bool garbage);
  Time frame_start_time(std::uint64_t frame_start, std::uint64_t frame_end) const;

  TiMmwaveStreamOptions options_;
  std::vector<std::byte> buffer_;
  std::size_t start_ = 0;             // first unconsumed byte in buffer_
  std::uint64_t start_offset_ = 0;    // absolute stream offset of buffer_[start_]
  std::size_t scanned_ = 0;          // bytes of the frame at start_ already searched for a magic word
  std::deque<Chunk> chunks_;
  TiMmwaveFrame frame_;
  bool have_last_frame_number_ = false;
  std::uint32_t last_frame_number_ = 0;
  TiMmwaveStreamCounters counters_;
};

}  // namespace cairn::drivers
