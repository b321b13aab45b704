#pragma once
// Pure decoder of an MTData2 payload (the DATA of a MID 0x36 frame, protocols.md §3.5) into an
// XsensMtData2. Walks `XDI (u16 BE) | size (u8) | value (BE)` packets until the payload is consumed.
//
// Not fatal (counted in the report, decoding continues with the next packet): an XDI not in the §3.5
// table (skipped by its size byte), a known XDI whose size byte does not match its precision and count
// (skipped), an XDI that repeats in one message (the later value wins), PositionEcef in a fixed-point
// precision (skipped as a bad size/precision). Fatal for the rest of the payload: a packet header or
// value that runs past the payload end (`truncated_at` names the payload offset); fields decoded before
// it are kept. No allocation, no logging; thread-safe (no state).

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/xsens/xsens_mtdata2.h"

namespace cairn::drivers {

struct XsensMtData2Report {
  bool truncated = false;             // a packet ran past the payload end
  std::size_t truncated_at = 0;       // payload offset of that packet's XDI
  std::uint16_t unknown_packets = 0;  // XDIs not in the table
  std::uint16_t bad_size_packets = 0; // known XDI, size byte inconsistent with its precision
  std::uint16_t duplicate_packets = 0;
  std::uint16_t first_unknown_xdi = 0;   // valid when unknown_packets > 0
  std::uint16_t first_bad_size_xdi = 0;  // valid when bad_size_packets > 0

  bool ok() const { return !truncated; }
  bool clean() const { return !truncated && unknown_packets == 0 && bad_size_packets == 0 && duplicate_packets == 0; }
};

// Decodes `payload` into `out` (reset first).
XsensMtData2Report decode_xsens_mtdata2(std::span<const std::byte> payload, XsensMtData2& out);

// Lifetime totals of a stream's MTData2 decoding, for the status topic.
struct XsensMtData2Counters {
  std::uint64_t messages = 0;
  std::uint64_t truncated_messages = 0;
  std::uint64_t unknown_packets = 0;
  std::uint64_t bad_size_packets = 0;
  std::uint64_t duplicate_packets = 0;

  void add(const XsensMtData2Report& report);
};

}  // namespace cairn::drivers
