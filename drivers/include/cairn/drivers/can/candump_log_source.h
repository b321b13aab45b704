#pragma once
// Reads a `candump -l` log (candump_log.h) line by line and yields each frame as the wire bytes the
// live CanSocket delivers (16-byte struct can_frame or 72-byte struct canfd_frame), so one decoder
// serves both live and replayed traffic. Timestamps are the log's own (wall clock, ns since the
// epoch); they are not sorted or corrected (real logs contain small backwards steps between frames
// taken from different kernel queues).
//
// A malformed line is returned as an Error naming its line number and counted; the next call continues
// with the following line, so a caller may either stop at the first error or skip and count.
// Not thread-safe; the spans in a CandumpLogFrame are valid until the next call to next().

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/candump_log.h"

namespace cairn::drivers {

struct CandumpLogFrame {
  Time log_time;                     // the line's timestamp
  std::string_view interface;        // "can0"
  std::span<const std::byte> wire;   // 16 or 72 bytes (struct can_frame / canfd_frame)
  CanFrame frame;                    // the same frame, already split into fields
  std::size_t line_number = 0;       // 1-based
  char direction = 0;                // 'T' / 'R' with candump -x, else 0
};

struct CandumpLogStats {
  std::uint64_t lines = 0;             // lines read (including blank and bad ones)
  std::uint64_t frames = 0;            // frames delivered
  std::uint64_t blank_lines = 0;
  std::uint64_t dropcount_lines = 0;   // "DROPCOUNT:" notes
  std::uint64_t dropped_frames = 0;    // sum of N over the DROPCOUNT lines
  std::uint64_t malformed_lines = 0;   // returned as errors
  std::uint64_t extended_frames = 0;
  std::uint64_t rtr_frames = 0;
  std::uint64_t fd_frames = 0;
  std::uint64_t error_frames = 0;
};

class CandumpLogSource {
 public:
  // Opens a log file; Error when it cannot be opened.
  static Result<std::unique_ptr<CandumpLogSource>> open(const std::filesystem::path& path);
  // Reads a log held in memory (copied).
  static std::unique_ptr<CandumpLogSource> from_string(std::string text);

  ~CandumpLogSource();
  CandumpLogSource(const CandumpLogSource&) = delete;
  CandumpLogSource& operator=(const CandumpLogSource&) = delete;

  // The next frame; nullopt at the end of the log (blank and DROPCOUNT lines are skipped and counted);
  // Error for a malformed line ("line N, column C: ...") or a read error.
  Result<std::optional<CandumpLogFrame>> next();

  const CandumpLogStats& stats() const { return stats_; }

 private:
  explicit CandumpLogSource(std::unique_ptr<std::istream> stream);

  std::unique_ptr<std::istream> stream_;
  std::string line_;
  std::array<std::byte, 72> wire_{};
  CandumpLogStats stats_;
};

}  // namespace cairn::drivers
