#pragma once
// Incremental Xbus frame parser for a serial byte stream (protocols.md §3.2). Feed it read() chunks of
// any size, in order; it delivers every complete frame whose checksum verifies, whatever the chunking.
//
// Resynchronisation: a candidate starts at any 0xFA. A candidate is rejected (and counted by reason,
// with the stream offset of its preamble) when the bus id is not 0xFF (unless accept_any_bus_id), the
// extended length is outside 255…2048, or the checksum fails. After a rejection only that preamble byte
// is dropped and the bytes already buffered are rescanned from the next 0xFA, so a valid frame that
// starts inside a rejected candidate (e.g. behind a false preamble in garbage) is never lost. Bytes that
// belong to no frame are counted as skipped.
//
// Allocation: one buffer of kXbusMaxFrameBytes at construction, none afterwards.
// Thread-safety: none; one parser per stream, used from one thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/xsens/xsens_xbus_frame.h"

namespace cairn::drivers {

enum class XbusRejectReason : std::uint8_t {
  kBadBusId = 0,          // byte after 0xFA is not 0xFF
  kBadExtendedLength,     // LEN = 0xFF with an extended length < 255 or > 2048
  kBadChecksum,           // bytes after the preamble do not sum to 0 mod 256
  kTruncatedAtEnd,        // finish(): the stream ended inside a candidate frame
};
inline constexpr std::size_t kXbusRejectReasonCount = 4;

const char* to_string(XbusRejectReason reason);

struct XbusRejection {
  XbusRejectReason reason = XbusRejectReason::kBadChecksum;
  std::uint64_t stream_offset = 0;  // offset of the rejected candidate's 0xFA
  std::size_t candidate_bytes = 0;  // bytes the candidate had when rejected
};

struct XbusParserCounters {
  std::uint64_t bytes_fed = 0;
  std::uint64_t frames = 0;
  std::uint64_t bytes_skipped = 0;  // bytes outside every accepted frame (garbage, rejected preambles)
  std::array<std::uint64_t, kXbusRejectReasonCount> rejected{};  // indexed by XbusRejectReason
  XbusRejection last_rejection;     // valid when total_rejected() > 0

  std::uint64_t rejected_for(XbusRejectReason r) const { return rejected[static_cast<std::size_t>(r)]; }
  std::uint64_t total_rejected() const;
};

// Receives the parser's output during feed()/finish(). on_frame's frame is valid only during the call.
class XbusFrameSink {
 public:
  virtual ~XbusFrameSink() = default;
  virtual void on_frame(const XbusFrame& frame) = 0;
  virtual void on_rejection(const XbusRejection& /*rejection*/) {}
};

struct XbusFrameParserOptions {
  bool accept_any_bus_id = false;  // accept frames with BID != 0xFF (multi-device Xbus masters)
};

class XbusFrameParser {
 public:
  explicit XbusFrameParser(XbusFrameParserOptions options = {});

  // Consumes all of `chunk`, calling sink.on_frame for each completed frame in stream order.
  void feed(std::span<const std::byte> chunk, XbusFrameSink& sink);

  // End of stream: rejects the incomplete candidate (kTruncatedAtEnd) and rescans its bytes, so frames
  // hidden behind a long false candidate are still delivered. The parser is then empty.
  void finish(XbusFrameSink& sink);

  // Forgets buffered bytes (e.g. after a reconnect) without counting them; counters are kept.
  void reset();

  std::size_t buffered_bytes() const { return size_; }
  const XbusParserCounters& counters() const { return counters_; }

 private:
  enum class Step : std::uint8_t { kNeedMore, kFrame, kReject };
  Step examine(XbusRejectReason& reason, std::size_t& frame_size) const;
  std::size_t bytes_wanted() const;
  void process_buffer(XbusFrameSink& sink);
  void reject_head(XbusRejectReason reason, XbusFrameSink& sink);

  XbusFrameParserOptions options_;
  std::array<std::byte, kXbusMaxFrameBytes> buffer_{};
  std::size_t size_ = 0;              // buffer_[0] is 0xFA whenever size_ > 0
  std::uint64_t buffer_offset_ = 0;   // stream offset of buffer_[0]
  std::uint64_t stream_position_ = 0; // bytes fed so far
  XbusParserCounters counters_;
};

}  // namespace cairn::drivers
