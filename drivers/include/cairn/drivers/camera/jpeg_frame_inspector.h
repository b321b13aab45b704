#pragma once
// Structural check of one JPEG image (an MJPEG camera buffer) without decoding pixels: SOI at byte 0,
// a well-formed chain of marker segments, a frame header (SOFn: size and component count), at least one
// scan (SOS) whose entropy-coded data is walked marker by marker, and an EOI. Anything else is
// rejected with a defect and the byte offset where it was found. Bytes after the EOI (UVC cameras
// sometimes pad `bytesused`) are accepted and reported in trailing_bytes.
//
// UVC MJPEG frames usually omit the Huffman tables (DHT); has_huffman_tables says whether the image
// carries its own, so a consumer knows to insert the standard tables before decoding (protocols.md §6.3).
//
// Pure function of the bytes: no allocation, no I/O, never throws. Safe on arbitrary input (fuzzed).

#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn::drivers {

enum class JpegDefect : std::uint8_t {
  kNone = 0,
  kTooShort,             // fewer than 4 bytes: cannot hold SOI + EOI
  kMissingSoi,           // byte 0..1 is not FF D8
  kExpectedMarker,       // a byte other than FF where a marker must start
  kUnexpectedMarker,     // a marker that cannot appear here (second SOI, EOI before any scan, reserved)
  kTruncatedSegment,     // a segment's length runs past the end of the buffer
  kBadSegmentLength,     // a segment length < 2, or not the size its contents require
  kBadFrameHeader,       // SOFn with zero width/height, 0 or > 4 components, or a second SOFn
  kScanBeforeFrame,      // SOS before any SOFn
  kBadScanHeader,        // SOS with 0 or > 4 components
  kMissingEoi,           // the data ends inside a scan or before an EOI
};

const char* to_string(JpegDefect defect);

struct JpegFrameInfo {
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint8_t components = 0;       // 1 = grey, 3 = YCbCr
  std::uint8_t precision_bits = 0;   // sample precision (8 for baseline)
  std::uint8_t frame_marker = 0;     // the SOFn marker byte: 0xC0 baseline, 0xC1 extended, 0xC2 progressive, ...
  bool progressive = false;          // SOF2 / SOF6 / SOF10 / SOF14
  bool has_huffman_tables = false;   // at least one DHT segment
  bool has_quantization_tables = false;  // at least one DQT segment
  std::uint16_t scans = 0;           // SOS segments seen
  std::size_t eoi_offset = 0;        // offset of the FF of the EOI marker
  std::size_t trailing_bytes = 0;    // bytes after the EOI
};

struct JpegInspection {
  JpegDefect defect = JpegDefect::kNone;
  std::size_t offset = 0;  // where the defect was found (kNone: 0)
  JpegFrameInfo info;      // fields filled so far, complete when ok()

  bool ok() const { return defect == JpegDefect::kNone; }
};

JpegInspection inspect_jpeg_frame(std::span<const std::byte> bytes);

}  // namespace cairn::drivers
