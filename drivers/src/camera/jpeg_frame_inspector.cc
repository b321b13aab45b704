#include "cairn/drivers/camera/jpeg_frame_inspector.h"

namespace cairn::drivers {
namespace {

// JPEG (ITU-T T.81 Annex B) marker codes used here.
constexpr std::uint8_t kSoi = 0xD8;
constexpr std::uint8_t kEoi = 0xD9;
constexpr std::uint8_t kSos = 0xDA;
constexpr std::uint8_t kDqt = 0xDB;
constexpr std::uint8_t kDht = 0xC4;
constexpr std::uint8_t kTem = 0x01;

std::uint8_t at(std::span<const std::byte> b, std::size_t i) { return static_cast<std::uint8_t>(b[i]); }
std::uint16_t be16(std::span<const std::byte> b, std::size_t i) {
  return static_cast<std::uint16_t>((at(b, i) << 8) | at(b, i + 1));
}

// SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
bool is_frame_marker(std::uint8_t m) { return m >= 0xC0 && m <= 0xCF && m != kDht && m != 0xC8 && m != 0xCC; }
bool is_restart_marker(std::uint8_t m) { return m >= 0xD0 && m <= 0xD7; }
bool is_progressive(std::uint8_t m) { return m == 0xC2 || m == 0xC6 || m == 0xCA || m == 0xCE; }

JpegInspection fail(JpegInspection& r, JpegDefect defect, std::size_t offset) {
  r.defect = defect;
  r.offset = offset;
  return r;
}

// Entropy-coded data runs until an FF that is followed by neither 00 (a stuffed FF byte), a restart
// marker, nor another FF (fill). Returns the offset of that marker's FF, or bytes.size() if none.
std::size_t skip_entropy_coded_data(std::span<const std::byte> bytes, std::size_t pos) {
  while (pos + 1 < bytes.size()) {
    if (at(bytes, pos) != 0xFF) {
      ++pos;
      continue;
    }
    const std::uint8_t next = at(bytes, pos + 1);
    if (next == 0x00 || is_restart_marker(next)) {
      pos += 2;
    } else if (next == 0xFF) {
      ++pos;
    } else {
      return pos;
    }
  }
  return bytes.size();
}

}  // namespace

const char* to_string(JpegDefect defect) {
  switch (defect) {
    case JpegDefect::kNone: return "ok";
    case JpegDefect::kTooShort: return "too short for a JPEG image";
    case JpegDefect::kMissingSoi: return "missing SOI marker (FF D8)";
    case JpegDefect::kExpectedMarker: return "expected a marker (FF)";
    case JpegDefect::kUnexpectedMarker: return "marker not allowed here";
    case JpegDefect::kTruncatedSegment: return "segment runs past the end of the data";
    case JpegDefect::kBadSegmentLength: return "bad segment length";
    case JpegDefect::kBadFrameHeader: return "bad frame header (SOFn)";
    case JpegDefect::kScanBeforeFrame: return "scan (SOS) before the frame header";
    case JpegDefect::kBadScanHeader: return "bad scan header (SOS)";
    case JpegDefect::kMissingEoi: return "missing EOI marker (truncated image)";
  }
  return "unknown defect";
}

JpegInspection inspect_jpeg_frame(std::span<const std::byte> bytes) {
  JpegInspection r;
  JpegFrameInfo& info = r.info;
  if (bytes.size() < 4) return fail(r, JpegDefect::kTooShort, 0);
  if (at(bytes, 0) != 0xFF || at(bytes, 1) != kSoi) return fail(r, JpegDefect::kMissingSoi, 0);
  bool have_frame = false;
  std::size_t pos = 2;
  while (true) {
    if (pos >= bytes.size()) return fail(r, JpegDefect::kMissingEoi, bytes.size());
    if (at(bytes, pos) != 0xFF) return fail(r, JpegDefect::kExpectedMarker, pos);
    const std::size_t marker_pos = pos;
    while (pos < bytes.size() && at(bytes, pos) == 0xFF) ++pos;  // fill bytes before a marker (B.1.1.2)
    if (pos >= bytes.size()) return fail(r, JpegDefect::kMissingEoi, bytes.size());
    const std::uint8_t marker = at(bytes, pos);
    const std::size_t ff_pos = pos - 1;
    ++pos;
    if (marker == kEoi) {
      if (info.scans == 0) return fail(r, JpegDefect::kUnexpectedMarker, ff_pos);
      info.eoi_offset = ff_pos;
      info.trailing_bytes = bytes.size() - pos;
      return r;
    }
    if (marker == kSoi || marker == 0x00) return fail(r, JpegDefect::kUnexpectedMarker, ff_pos);
    if (marker == kTem || is_restart_marker(marker)) continue;  // standalone markers without a length
    if (pos + 2 > bytes.size()) return fail(r, JpegDefect::kTruncatedSegment, marker_pos);
    const std::size_t length = be16(bytes, pos);  // includes the two length bytes
    if (length < 2) return fail(r, JpegDefect::kBadSegmentLength, pos);
    if (pos + length > bytes.size()) return fail(r, JpegDefect::kTruncatedSegment, pos);
    const std::size_t body = pos + 2;
    const std::size_t body_length = length - 2;
    if (is_frame_marker(marker)) {
      // P(1) Y(2) X(2) Nf(1), then Nf × {C, H/V, Tq}.
      if (have_frame) return fail(r, JpegDefect::kBadFrameHeader, ff_pos);
      if (body_length < 6) return fail(r, JpegDefect::kBadSegmentLength, pos);
      const std::uint8_t nf = at(bytes, body + 5);
      if (body_length != 6 + 3 * static_cast<std::size_t>(nf)) return fail(r, JpegDefect::kBadSegmentLength, pos);
      info.precision_bits = at(bytes, body);
      info.height = be16(bytes, body + 1);
      info.width = be16(bytes, body + 3);
      info.components = nf;
      info.frame_marker = marker;
      info.progressive = is_progressive(marker);
      if (info.width == 0 || info.height == 0 || nf == 0 || nf > 4) {
        return fail(r, JpegDefect::kBadFrameHeader, body);
      }
      have_frame = true;
    } else if (marker == kDht) {
      info.has_huffman_tables = true;
    } else if (marker == kDqt) {
      info.has_quantization_tables = true;
    } else if (marker == kSos) {
      // Ns(1), Ns × {Cs, Td/Ta}, Ss(1), Se(1), Ah/Al(1).
      if (!have_frame) return fail(r, JpegDefect::kScanBeforeFrame, ff_pos);
      if (body_length < 1) return fail(r, JpegDefect::kBadSegmentLength, pos);
      const std::uint8_t ns = at(bytes, body);
      if (ns == 0 || ns > 4) return fail(r, JpegDefect::kBadScanHeader, body);
      if (body_length != 4 + 2 * static_cast<std::size_t>(ns)) return fail(r, JpegDefect::kBadSegmentLength, pos);
      ++info.scans;
      pos = skip_entropy_coded_data(bytes, pos + length);
      if (pos >= bytes.size()) return fail(r, JpegDefect::kMissingEoi, bytes.size());
      continue;
    } else if (marker < 0xC0) {
      return fail(r, JpegDefect::kUnexpectedMarker, ff_pos);  // reserved (02..BF)
    }
    pos += length;  // APPn, COM, DRI, DNL, DAC, ... : skipped by length
  }
}

}  // namespace cairn::drivers
