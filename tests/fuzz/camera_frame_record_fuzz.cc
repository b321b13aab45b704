// libFuzzer target: camera frame record decoding on arbitrary bytes; an accepted record re-encodes to
// the same header fields and payload, and its payload is handed to the YUYV check and JPEG inspector.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "cairn/drivers/camera/camera_frame_record.h"
#include "cairn/drivers/camera/jpeg_frame_inspector.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/yuyv_frame.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  const cairn::Result<CameraFrameRecordView> view = decode_camera_frame_record(bytes);
  if (!view.ok()) return 0;
  if (view->payload.size() != view->header.payload_bytes) std::abort();
  std::vector<std::byte> again(kCameraFrameRecordHeaderBytes + view->payload.size());
  if (!encode_camera_frame_record(view->header, view->payload, again).ok()) std::abort();
  const cairn::Result<CameraFrameRecordView> back = decode_camera_frame_record(again);
  if (!back.ok() || back->header.sequence != view->header.sequence ||
      back->header.device_time_ns != view->header.device_time_ns ||
      !std::equal(back->payload.begin(), back->payload.end(), view->payload.begin(), view->payload.end())) {
    std::abort();
  }
  if (view->header.fourcc == kFourccMjpeg) (void)inspect_jpeg_frame(view->payload);
  const YuyvLayout layout{view->header.width, view->header.height, view->header.bytes_per_line};
  if (check_yuyv_frame(layout, view->payload.size()) == YuyvDefect::kNone &&
      static_cast<std::uint64_t>(layout.width) * layout.height <= 1U << 16) {
    std::vector<std::uint8_t> gray(static_cast<std::size_t>(layout.width) * layout.height);
    if (yuyv_to_gray(layout, view->payload, gray) != YuyvDefect::kNone) std::abort();
  }
  return 0;
}
