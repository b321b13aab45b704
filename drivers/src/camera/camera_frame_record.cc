#include "cairn/drivers/camera/camera_frame_record.h"

#include <algorithm>
#include <string>

#include "../velodyne/le_bytes.h"

namespace cairn::drivers {
namespace {

using velodyne_detail::read_u16le;
using velodyne_detail::read_u32le;
using velodyne_detail::write_u16le;
using velodyne_detail::write_u32le;

constexpr std::uint32_t kMagic = 0x464D4143;  // "CAMF" read little-endian
constexpr std::uint32_t kKnownFlags =
    CameraFrameRecordFlags::kDeviceTimeMonotonic | CameraFrameRecordFlags::kStartOfExposure;

Error reject(const std::string& what, std::size_t offset) {
  return Error{"camera frame record: " + what + " at byte " + std::to_string(offset)};
}

}  // namespace

Result<std::size_t> encode_camera_frame_record_header(const CameraFrameRecordHeader& h, std::span<std::byte> out) {
  if (out.size() < kCameraFrameRecordHeaderBytes) {
    return Error{"camera frame record: buffer of " + std::to_string(out.size()) + " bytes is smaller than the header"};
  }
  const auto time = static_cast<std::uint64_t>(h.device_time_ns);
  write_u32le(out, 0, kMagic);
  write_u16le(out, 4, kCameraFrameRecordVersion);
  write_u16le(out, 6, static_cast<std::uint16_t>(kCameraFrameRecordHeaderBytes));
  write_u32le(out, 8, h.fourcc);
  write_u32le(out, 12, h.width);
  write_u32le(out, 16, h.height);
  write_u32le(out, 20, h.bytes_per_line);
  write_u32le(out, 24, h.sequence);
  write_u32le(out, 28, h.flags);
  write_u32le(out, 32, static_cast<std::uint32_t>(time & 0xFFFFFFFFU));
  write_u32le(out, 36, static_cast<std::uint32_t>(time >> 32));
  write_u32le(out, 40, h.payload_bytes);
  write_u32le(out, 44, h.v4l2_buffer_flags);
  return kCameraFrameRecordHeaderBytes;
}

Result<std::size_t> encode_camera_frame_record(CameraFrameRecordHeader header, std::span<const std::byte> payload,
                                               std::span<std::byte> out) {
  if (payload.size() > UINT32_MAX) return Error{"camera frame record: payload larger than 4 GiB"};
  header.payload_bytes = static_cast<std::uint32_t>(payload.size());
  const std::size_t total = kCameraFrameRecordHeaderBytes + payload.size();
  if (out.size() < total) {
    return Error{"camera frame record: buffer of " + std::to_string(out.size()) + " bytes, record needs " +
                 std::to_string(total)};
  }
  Result<std::size_t> written = encode_camera_frame_record_header(header, out);
  if (!written.ok()) return written;
  std::copy(payload.begin(), payload.end(), out.begin() + static_cast<std::ptrdiff_t>(kCameraFrameRecordHeaderBytes));
  return total;
}

Result<CameraFrameRecordView> decode_camera_frame_record(std::span<const std::byte> record) {
  if (record.size() < kCameraFrameRecordHeaderBytes) {
    return reject("truncated header (" + std::to_string(record.size()) + " of 48 bytes)", record.size());
  }
  if (read_u32le(record, 0) != kMagic) return reject("wrong magic (not CAMF)", 0);
  const std::uint16_t version = read_u16le(record, 4);
  if (version != kCameraFrameRecordVersion) return reject("unsupported version " + std::to_string(version), 4);
  const std::size_t header_bytes = read_u16le(record, 6);
  if (header_bytes < kCameraFrameRecordHeaderBytes || header_bytes > record.size()) {
    return reject("bad header_bytes " + std::to_string(header_bytes), 6);
  }
  CameraFrameRecordView view;
  CameraFrameRecordHeader& h = view.header;
  h.fourcc = read_u32le(record, 8);
  h.width = read_u32le(record, 12);
  h.height = read_u32le(record, 16);
  h.bytes_per_line = read_u32le(record, 20);
  h.sequence = read_u32le(record, 24);
  h.flags = read_u32le(record, 28);
  h.device_time_ns = static_cast<std::int64_t>(static_cast<std::uint64_t>(read_u32le(record, 32)) |
                                               (static_cast<std::uint64_t>(read_u32le(record, 36)) << 32));
  h.payload_bytes = read_u32le(record, 40);
  h.v4l2_buffer_flags = read_u32le(record, 44);
  if (h.width == 0 || h.width > kCameraFrameRecordMaxDimension) return reject("bad width " + std::to_string(h.width), 12);
  if (h.height == 0 || h.height > kCameraFrameRecordMaxDimension) {
    return reject("bad height " + std::to_string(h.height), 16);
  }
  if ((h.flags & ~kKnownFlags) != 0) return reject("unknown flags", 28);
  if (h.payload_bytes != record.size() - header_bytes) {
    return reject("payload_bytes " + std::to_string(h.payload_bytes) + " but " +
                      std::to_string(record.size() - header_bytes) + " bytes follow the header",
                  40);
  }
  view.payload = record.subspan(header_bytes);
  return view;
}

CameraFrame to_camera_frame(const CameraFrameRecordView& view, Time receive_time) {
  CameraFrame frame;
  frame.receive_time = receive_time;
  if ((view.header.flags & CameraFrameRecordFlags::kDeviceTimeMonotonic) != 0) {
    frame.device_time = Time::from_ns(view.header.device_time_ns);
  }
  frame.width = view.header.width;
  frame.height = view.header.height;
  frame.fourcc = view.header.fourcc;
  frame.bytes_per_line = view.header.bytes_per_line;
  frame.sequence = view.header.sequence;
  frame.data.assign(view.payload.begin(), view.payload.end());
  return frame;
}

}  // namespace cairn::drivers
