#pragma once
// Decoder stage of one V4L2 camera source (live or replayed), present when the DDS outlet publishes
// cameras: camera frame records (drivers/camera/camera_frame_record.h) in, CompressedImageFrames out to
// a CameraImageSink, at most as often as the sink wants them (the rate limit is asked before any
// conversion, so skipped frames cost only the record header check).
//  * MJPG records: the payload is checked structurally (drivers/camera/jpeg_frame_inspector.h) and
//    handed over byte for byte as format "jpeg" (no re-encoding; UVC padding after the EOI included).
//  * YUYV records: converted to RGB (BT.601, drivers/camera/yuyv_frame.h) and encoded as PNG.
// Bad records are counted per reason, never fatal; a slow sink never blocks the stage (mailbox).

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/compressed_image.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"
#include "cairn/drivers/camera/camera_frame_record.h"

namespace cairn::daemon {

enum class CameraImageDefect : std::uint8_t {
  kNone = 0,
  kMalformedRecord,    // not a valid camera frame record
  kMalformedJpeg,      // MJPG payload that is no complete JPEG
  kBadYuyv,            // YUYV payload shorter than its layout, odd width, ...
  kUnsupportedFormat,  // a fourcc other than MJPG / YUYV
  kEncodeFailed,       // PNG encoding failed
};
inline constexpr std::size_t kCameraImageDefectCount = 6;
const char* to_string(CameraImageDefect defect);

// Reused conversion buffers (one set per stage).
struct CameraImageScratch {
  std::vector<std::uint8_t> rgb;
  std::vector<std::uint8_t> png_rows;
};

// Fills `out` (stamp, format, size, sequence, data; not `offered`) from a decoded record. Pure apart
// from the buffers; allocation-free once they reached the frame size.
CameraImageDefect fill_compressed_image(const drivers::CameraFrameRecordView& record, Time receive_time,
                                        CameraImageScratch& scratch, CompressedImageFrame& out);

struct CameraStageStats {
  std::uint64_t records = 0;
  std::uint64_t published = 0;  // handed to the sink
  std::uint64_t skipped = 0;    // not wanted by the sink (rate limit)
  std::uint64_t errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
};

class CameraStage : public Stage {
 public:
  CameraStage(BoundedQueue& input, PacketPool& pool, CameraImageSink& sink, std::size_t camera_index);
  ~CameraStage() override;

  bool poll_once(StageMetrics& metrics) override;
  CameraStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
