#include "cairn/daemon/camera_stage.h"

#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/png_encoder.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/drivers/camera/jpeg_frame_inspector.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/yuyv_frame.h"

namespace cairn::daemon {
namespace {
constexpr int kPngZlibLevel = 1;  // fastest: the outlet publishes a few frames a second
}  // namespace

const char* to_string(CameraImageDefect defect) {
  switch (defect) {
    case CameraImageDefect::kNone: return "none";
    case CameraImageDefect::kMalformedRecord: return "malformed_record";
    case CameraImageDefect::kMalformedJpeg: return "malformed_jpeg";
    case CameraImageDefect::kBadYuyv: return "bad_yuyv";
    case CameraImageDefect::kUnsupportedFormat: return "unsupported_format";
    case CameraImageDefect::kEncodeFailed: return "encode_failed";
  }
  return "unknown";
}

CameraImageDefect fill_compressed_image(const drivers::CameraFrameRecordView& record, Time receive_time,
                                        CameraImageScratch& scratch, CompressedImageFrame& out) {
  const drivers::CameraFrameRecordHeader& h = record.header;
  out.stamp = (h.flags & drivers::CameraFrameRecordFlags::kDeviceTimeMonotonic) != 0
                  ? Time::from_ns(h.device_time_ns)
                  : receive_time;
  out.width = h.width;
  out.height = h.height;
  out.camera_sequence = h.sequence;
  if (h.fourcc == drivers::kFourccMjpeg) {
    if (!drivers::inspect_jpeg_frame(record.payload).ok()) return CameraImageDefect::kMalformedJpeg;
    out.format = "jpeg";
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(record.payload.data());
    out.data.assign(bytes, bytes + record.payload.size());
    return CameraImageDefect::kNone;
  }
  if (h.fourcc == drivers::kFourccYuyv) {
    const drivers::YuyvLayout layout{h.width, h.height, h.bytes_per_line};
    if (drivers::check_yuyv_frame(layout, record.payload.size()) != drivers::YuyvDefect::kNone) {
      return CameraImageDefect::kBadYuyv;
    }
    scratch.rgb.resize(static_cast<std::size_t>(h.width) * h.height * 3);
    if (drivers::yuyv_to_rgb(layout, record.payload, scratch.rgb) != drivers::YuyvDefect::kNone) {
      return CameraImageDefect::kBadYuyv;
    }
    const PngImage image{h.width, h.height, PngColor::kRgb8, scratch.rgb};
    if (!encode_png(image, kPngZlibLevel, scratch.png_rows, out.data).ok()) return CameraImageDefect::kEncodeFailed;
    out.format = "png";
    return CameraImageDefect::kNone;
  }
  return CameraImageDefect::kUnsupportedFormat;
}

struct CameraStage::Impl {
  Impl(BoundedQueue& in, PacketPool& p, CameraImageSink& s, std::size_t index)
      : input(in), pool(p), sink(s), camera(index) {}

  BoundedQueue& input;
  PacketPool& pool;
  CameraImageSink& sink;
  std::size_t camera;
  CameraImageScratch scratch;
  ReasonCounters<CameraImageDefect, kCameraImageDefectCount> errors;
  std::atomic<std::uint64_t> records{0};
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> skipped{0};

  void process(const PacketSlot& slot) {
    records.fetch_add(1, std::memory_order_relaxed);
    const auto record = drivers::decode_camera_frame_record(std::span<const std::byte>(slot.data, slot.size));
    if (!record) {
      errors.count(CameraImageDefect::kMalformedRecord);
      return;
    }
    const Time now = monotonic_now();
    CompressedImageFrame* frame = sink.camera_frame_slot(camera, now);
    if (frame == nullptr) {
      skipped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const CameraImageDefect defect = fill_compressed_image(*record, slot.receive_time, scratch, *frame);
    if (defect != CameraImageDefect::kNone) {
      errors.count(defect);
      return;
    }
    frame->offered = monotonic_now();
    sink.publish_camera_frame(camera);
    published.fetch_add(1, std::memory_order_relaxed);
  }
};

CameraStage::CameraStage(BoundedQueue& input, PacketPool& pool, CameraImageSink& sink, std::size_t camera_index)
    : impl_(std::make_unique<Impl>(input, pool, sink, camera_index)) {}

CameraStage::~CameraStage() = default;

bool CameraStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

CameraStageStats CameraStage::stats() const {
  const Impl& i = *impl_;
  CameraStageStats s;
  s.records = i.records.load();
  s.published = i.published.load();
  s.skipped = i.skipped.load();
  s.errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  return s;
}

}  // namespace cairn::daemon
