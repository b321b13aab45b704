#pragma once
// Splits a live `candump -L` byte stream (the candump_log.h line format, read from a pty, FIFO or
// character device in chunks of any size) into CAN frames, each as the wire bytes the live CanSocket
// delivers (16-byte struct can_frame or 72-byte struct canfd_frame), so one decoder stage serves a
// SocketCAN bus and a candump stream alike.
//
// A line may straddle any number of chunks; it is parsed when its '\n' arrives. A line that does not
// parse is counted with its 1-based line number (last_error holds "line N, column C: ..."), never
// delivered, and the stream goes on with the next line. A line longer than kCandumpMaxLineBytes (no
// valid line is: a 64-byte CAN FD frame with a nanosecond stamp and a 15-character interface is about
// 170 bytes) is discarded up to its '\n' and counted as overlong. CAN FD lines are delivered only with
// fd_frames (a SocketCAN socket without CAN_RAW_FD_FRAMES never sees them); otherwise counted.
// Blank lines and "DROPCOUNT:" notes are counted, not delivered.
//
// The line's own timestamp is handed to the sink (log_time, the writer's wall clock) but the caller
// stamps frames with the host receive time of the chunk: see docs/DRIVERS.md.
//
// Allocation: the line buffer (kCandumpMaxLineBytes) at construction; the error path allocates its
// message. Thread-safety: none; one splitter per stream, used from one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"

namespace cairn::drivers {

inline constexpr std::size_t kCandumpMaxLineBytes = 512;

struct CandumpStreamFrame {
  std::span<const std::byte> wire;  // 16 or 72 bytes, valid during on_frame only
  CanFrame frame;                   // the same frame, split into fields
  Time log_time;                    // the line's stamp (ns since the epoch, the writer's clock)
  std::uint64_t line_number = 0;    // 1-based, counted from the splitter's construction or reset()
};

struct CandumpStreamStats {
  std::uint64_t bytes = 0;
  std::uint64_t lines = 0;             // complete lines seen (every kind)
  std::uint64_t frames = 0;            // delivered to the sink
  std::uint64_t blank_lines = 0;
  std::uint64_t dropcount_lines = 0;   // "DROPCOUNT:" notes of the writer
  std::uint64_t dropped_frames = 0;    // sum of N over those notes
  std::uint64_t malformed_lines = 0;   // did not parse
  std::uint64_t overlong_lines = 0;    // longer than kCandumpMaxLineBytes
  std::uint64_t fd_refused = 0;        // CAN FD lines without fd_frames
  std::uint64_t last_error_line = 0;   // line number of the latest malformed/overlong/refused line
  std::string last_error;              // its message

  std::uint64_t rejected_lines() const { return malformed_lines + overlong_lines + fd_refused; }
};

class CandumpStreamSink {
 public:
  virtual ~CandumpStreamSink() = default;
  virtual void on_frame(const CandumpStreamFrame& frame) = 0;
};

struct CandumpStreamSplitterOptions {
  bool fd_frames = false;  // deliver CAN FD lines (72-byte wire frames)
};

class CandumpStreamSplitter {
 public:
  explicit CandumpStreamSplitter(CandumpStreamSplitterOptions options = {});

  // Parses every line the chunk completes, in order, calling sink.on_frame for each frame.
  void feed(std::span<const std::byte> chunk, CandumpStreamSink& sink);
  // Drops a partial line (the stream was reopened: its tail will never come). Counters and the line
  // number carry on.
  void discard_partial_line();

  const CandumpStreamStats& stats() const { return stats_; }

 private:
  void finish_line(CandumpStreamSink& sink);
  void reject(std::string message);

  CandumpStreamSplitterOptions options_;
  std::array<char, kCandumpMaxLineBytes> line_{};
  std::size_t line_size_ = 0;
  bool overlong_ = false;
  std::array<std::byte, 72> wire_{};
  CandumpStreamStats stats_;
};

}  // namespace cairn::drivers
