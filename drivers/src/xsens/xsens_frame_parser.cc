#include "cairn/drivers/xsens/xsens_frame_parser.h"

#include <algorithm>
#include <cstring>

namespace cairn::drivers {
namespace {

constexpr std::byte kPreambleByte{kXbusPreamble};

std::uint8_t u8(std::byte b) { return static_cast<std::uint8_t>(b); }

}  // namespace

const char* to_string(XbusRejectReason reason) {
  switch (reason) {
    case XbusRejectReason::kBadBusId: return "bad bus id";
    case XbusRejectReason::kBadExtendedLength: return "bad extended length";
    case XbusRejectReason::kBadChecksum: return "bad checksum";
    case XbusRejectReason::kTruncatedAtEnd: return "truncated at end of stream";
  }
  return "unknown";
}

std::uint64_t XbusParserCounters::total_rejected() const {
  std::uint64_t total = 0;
  for (const std::uint64_t n : rejected) total += n;
  return total;
}

XbusFrameParser::XbusFrameParser(XbusFrameParserOptions options) : options_(options) {}

void XbusFrameParser::reset() {
  size_ = 0;
  buffer_offset_ = stream_position_;
}

// How many bytes the candidate in the buffer needs before examine() can decide more.
std::size_t XbusFrameParser::bytes_wanted() const {
  if (size_ < 4) return 4;
  const std::uint8_t len = u8(buffer_[3]);
  if (len != kXbusExtendedLengthMarker) return 4U + len + 1U;
  if (size_ < 6) return 6;
  const std::size_t ext = (static_cast<std::size_t>(u8(buffer_[4])) << 8) | u8(buffer_[5]);
  return 6U + ext + 1U;
}

XbusFrameParser::Step XbusFrameParser::examine(XbusRejectReason& reason, std::size_t& frame_size) const {
  if (size_ >= 2 && !options_.accept_any_bus_id && u8(buffer_[1]) != kXbusMasterBusId) {
    reason = XbusRejectReason::kBadBusId;
    return Step::kReject;
  }
  if (size_ < 4) return Step::kNeedMore;
  std::size_t header = 4;
  std::size_t payload = u8(buffer_[3]);
  if (payload == kXbusExtendedLengthMarker) {
    if (size_ < 6) return Step::kNeedMore;
    header = 6;
    payload = (static_cast<std::size_t>(u8(buffer_[4])) << 8) | u8(buffer_[5]);
    if (payload < kXbusMinExtendedPayload || payload > kXbusMaxExtendedPayload) {
      reason = XbusRejectReason::kBadExtendedLength;
      return Step::kReject;
    }
  }
  frame_size = header + payload + 1;
  if (size_ < frame_size) return Step::kNeedMore;
  unsigned sum = 0;
  for (std::size_t i = 1; i < frame_size; ++i) sum += u8(buffer_[i]);
  if ((sum & 0xFF) != 0) {
    reason = XbusRejectReason::kBadChecksum;
    return Step::kReject;
  }
  return Step::kFrame;
}

void XbusFrameParser::reject_head(XbusRejectReason reason, XbusFrameSink& sink) {
  const XbusRejection rejection{reason, buffer_offset_, size_};
  ++counters_.rejected[static_cast<std::size_t>(reason)];
  counters_.last_rejection = rejection;
  sink.on_rejection(rejection);
  // Drop only the preamble; keep everything from the next 0xFA for a rescan.
  const std::byte* begin = buffer_.data();
  const std::byte* next = std::find(begin + 1, begin + size_, kPreambleByte);
  const std::size_t dropped = static_cast<std::size_t>(next - begin);
  counters_.bytes_skipped += dropped;
  size_ -= dropped;
  if (size_ > 0) std::memmove(buffer_.data(), next, size_);
  buffer_offset_ += dropped;
}

// Decides about the buffered candidate(s) as far as the buffered bytes allow.
void XbusFrameParser::process_buffer(XbusFrameSink& sink) {
  while (size_ > 0) {
    XbusRejectReason reason{};
    std::size_t frame_size = 0;
    const Step step = examine(reason, frame_size);
    if (step == Step::kNeedMore) return;
    if (step == Step::kReject) {
      reject_head(reason, sink);
      continue;
    }
    XbusFrame frame;
    frame.bus_id = u8(buffer_[1]);
    frame.mid = u8(buffer_[2]);
    const std::size_t header = u8(buffer_[3]) == kXbusExtendedLengthMarker ? 6 : 4;
    frame.payload = std::span<const std::byte>(buffer_.data() + header, frame_size - header - 1);
    frame.bytes = std::span<const std::byte>(buffer_.data(), frame_size);
    frame.stream_offset = buffer_offset_;
    ++counters_.frames;
    sink.on_frame(frame);
    // Bytes after the frame: skip to the next preamble.
    const std::byte* begin = buffer_.data();
    const std::byte* next = std::find(begin + frame_size, begin + size_, kPreambleByte);
    const std::size_t consumed = static_cast<std::size_t>(next - begin);
    counters_.bytes_skipped += consumed - frame_size;
    size_ -= consumed;
    if (size_ > 0) std::memmove(buffer_.data(), next, size_);
    buffer_offset_ += consumed;
  }
}

void XbusFrameParser::feed(std::span<const std::byte> chunk, XbusFrameSink& sink) {
  counters_.bytes_fed += chunk.size();
  std::size_t pos = 0;
  while (pos < chunk.size()) {
    if (size_ == 0) {
      const auto* start = chunk.data() + pos;
      const auto* end = chunk.data() + chunk.size();
      const auto* found = std::find(start, end, kPreambleByte);
      const auto skipped = static_cast<std::size_t>(found - start);
      counters_.bytes_skipped += skipped;
      pos += skipped;
      if (found == end) break;
      buffer_offset_ = stream_position_ + pos;
    }
    // Copy just what the current candidate needs, so a frame never straddles the buffer's end and the
    // bytes after a complete frame stay in the chunk.
    const std::size_t wanted = std::max(bytes_wanted(), size_ + 1) - size_;
    const std::size_t take = std::min(wanted, chunk.size() - pos);
    std::memcpy(buffer_.data() + size_, chunk.data() + pos, take);
    size_ += take;
    pos += take;
    process_buffer(sink);
  }
  stream_position_ += chunk.size();
}

void XbusFrameParser::finish(XbusFrameSink& sink) {
  while (size_ > 0) {
    reject_head(XbusRejectReason::kTruncatedAtEnd, sink);
    process_buffer(sink);
  }
}

}  // namespace cairn::drivers
