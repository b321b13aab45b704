#include "cairn/drivers/dosimeter/bgeigie_stream_parser.h"

namespace cairn::drivers {

BgeigieStreamParser::BgeigieStreamParser() { line_.reserve(kBgeigieMaxLineBytes); }

void BgeigieStreamParser::feed(std::span<const std::byte> bytes, Time receive_time, BgeigieReadingSink& sink) {
  for (const std::byte b : bytes) {
    const char c = static_cast<char>(b);
    if (c == '\n') {
      finish_line(receive_time, sink);
      continue;
    }
    if (overlong_) continue;
    if (line_.size() == kBgeigieMaxLineBytes) {
      overlong_ = true;
      line_.clear();
      continue;
    }
    line_.push_back(c);
  }
}

void BgeigieStreamParser::finish_line(Time receive_time, BgeigieReadingSink& sink) {
  ++counters_.lines;
  if (overlong_) {
    overlong_ = false;
    ++counters_.overlong;
    ++counters_.rejected;
    counters_.last_error = "line " + std::to_string(counters_.lines) + ": longer than " +
                           std::to_string(kBgeigieMaxLineBytes) + " bytes";
    return;
  }
  const auto parsed = parse_bgeigie_line(line_, counters_.lines);
  line_.clear();
  if (!parsed) {
    ++counters_.rejected;
    counters_.last_error = parsed.error().message;
    return;
  }
  if (parsed->kind != BgeigieLineKind::kReading) {
    ++counters_.comments;
    return;
  }
  ++counters_.readings;
  sink.on_reading(parsed->reading, receive_time);
}

}  // namespace cairn::drivers
