#pragma once
// The raw-recording form of one V4L2 frame (StreamKind::kCamera): a fixed 48-byte little-endian header
// followed by the frame bytes exactly as the driver delivered them (MJPEG passthrough, YUYV rows with
// their stride padding). The host receive time is not in the record: it is the packet's log time.
//
//   offset size field
//        0    4 magic "CAMF" (43 41 4D 46)
//        4    2 version (1)
//        6    2 header_bytes (48; a reader skips a longer header of a newer version)
//        8    4 fourcc (V4L2 pixel format, e.g. 'MJPG', 'YUYV')
//       12    4 width (pixels)
//       16    4 height (pixels)
//       20    4 bytes_per_line (0 for compressed formats)
//       24    4 sequence (V4L2 buffer sequence; gaps are dropped frames)
//       28    4 flags (CameraFrameRecordFlags)
//       32    8 device_time_ns (V4L2 buffer timestamp, CLOCK_MONOTONIC; valid with kDeviceTimeMonotonic)
//       40    4 payload_bytes (== record size − header_bytes)
//       44    4 v4l2_buffer_flags (struct v4l2_buffer.flags as dequeued)
//       48      payload
//
// Encoding and decoding are pure functions (decode is fuzzed); neither allocates except to_camera_frame.

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/core/measurements.h"
#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

inline constexpr std::size_t kCameraFrameRecordHeaderBytes = 48;
inline constexpr std::uint16_t kCameraFrameRecordVersion = 1;
inline constexpr std::uint32_t kCameraFrameRecordMaxDimension = 65535;  // width / height limit

struct CameraFrameRecordFlags {
  static constexpr std::uint32_t kDeviceTimeMonotonic = 1U << 0;  // device_time_ns is CLOCK_MONOTONIC
  static constexpr std::uint32_t kStartOfExposure = 1U << 1;      // stamped at start of exposure (else end of frame)
};

struct CameraFrameRecordHeader {
  std::uint32_t fourcc = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t bytes_per_line = 0;
  std::uint32_t sequence = 0;
  std::uint32_t flags = 0;
  std::int64_t device_time_ns = 0;
  std::uint32_t payload_bytes = 0;
  std::uint32_t v4l2_buffer_flags = 0;
};

struct CameraFrameRecordView {
  CameraFrameRecordHeader header;
  std::span<const std::byte> payload;  // points into the decoded bytes
};

// Writes the 48-byte header into out[0, 48) so the payload can be copied straight behind it (the live
// source does that from the mmap buffer). Error when out is shorter than the header.
Result<std::size_t> encode_camera_frame_record_header(const CameraFrameRecordHeader& header, std::span<std::byte> out);

// Header + payload (header.payload_bytes is set from payload.size()). Error when out is too small or the
// payload exceeds 4 GiB. Returns the record size.
Result<std::size_t> encode_camera_frame_record(CameraFrameRecordHeader header, std::span<const std::byte> payload,
                                               std::span<std::byte> out);

// Rejects (with the reason and byte offset in the message): short input, wrong magic, unknown version,
// header_bytes < 48 or past the end, payload_bytes ≠ the bytes that follow the header, width/height
// of 0 or above kCameraFrameRecordMaxDimension, and unknown flag bits.
Result<CameraFrameRecordView> decode_camera_frame_record(std::span<const std::byte> record);

// An owning CameraFrame (copies the payload); device_time is set only with kDeviceTimeMonotonic.
CameraFrame to_camera_frame(const CameraFrameRecordView& view, Time receive_time);

}  // namespace cairn::drivers
