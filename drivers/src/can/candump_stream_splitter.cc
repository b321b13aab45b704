#include "cairn/drivers/can/candump_stream_splitter.h"

#include <string_view>
#include <utility>

#include "cairn/drivers/can/candump_log.h"

namespace cairn::drivers {

CandumpStreamSplitter::CandumpStreamSplitter(CandumpStreamSplitterOptions options) : options_(options) {}

void CandumpStreamSplitter::feed(std::span<const std::byte> chunk, CandumpStreamSink& sink) {
  stats_.bytes += chunk.size();
  for (const std::byte b : chunk) {
    const char c = static_cast<char>(b);
    if (c == '\n') {
      finish_line(sink);
      continue;
    }
    if (line_size_ == line_.size()) {
      overlong_ = true;  // keep discarding until the newline
      continue;
    }
    line_[line_size_++] = c;
  }
}

void CandumpStreamSplitter::discard_partial_line() {
  line_size_ = 0;
  overlong_ = false;
}

void CandumpStreamSplitter::reject(std::string message) {
  stats_.last_error_line = stats_.lines;
  stats_.last_error = std::move(message);
}

void CandumpStreamSplitter::finish_line(CandumpStreamSink& sink) {
  ++stats_.lines;
  const std::string_view line(line_.data(), line_size_);
  const bool overlong = overlong_;
  discard_partial_line();
  if (overlong) {
    ++stats_.overlong_lines;
    reject("line " + std::to_string(stats_.lines) + ": longer than " + std::to_string(kCandumpMaxLineBytes) +
           " bytes; expected one candump -L frame line");
    return;
  }
  auto parsed = parse_candump_line(line, stats_.lines);
  if (!parsed) {
    ++stats_.malformed_lines;
    reject(parsed.error().message);
    return;
  }
  switch (parsed->kind) {
    case CandumpLineKind::kBlank: ++stats_.blank_lines; return;
    case CandumpLineKind::kDropCount:
      ++stats_.dropcount_lines;
      stats_.dropped_frames += parsed->dropped_frames;
      return;
    case CandumpLineKind::kFrame: break;
  }
  const CanFrame& frame = parsed->record.frame;
  if (frame.fd && !options_.fd_frames) {
    ++stats_.fd_refused;
    reject("line " + std::to_string(stats_.lines) + ": CAN FD frame on a stream without fd_frames");
    return;
  }
  auto size = encode_wire_frame(frame, wire_);
  if (!size) {
    ++stats_.malformed_lines;
    reject("line " + std::to_string(stats_.lines) + ": " + size.error().message);
    return;
  }
  ++stats_.frames;
  sink.on_frame(CandumpStreamFrame{std::span<const std::byte>(wire_.data(), *size), frame, parsed->record.timestamp,
                                   stats_.lines});
}

}  // namespace cairn::drivers
