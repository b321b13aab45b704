#include "cairn/daemon/ti_mmwave_radar_stage.h"

#include <array>

#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"

namespace cairn::daemon {
namespace {
// Reasons: the decoder's frame statuses (index 0, kOk, stands for "truncated by a new magic word").
enum class RadarErrorReason : std::uint8_t {};
constexpr std::size_t kRadarErrorReasonCount = drivers::kTiMmwaveFrameStatusCount;

drivers::TiMmwaveStreamOptions stream_options(const SourceOptions& source) {
  drivers::TiMmwaveStreamOptions o;
  o.baud_rate = static_cast<int>(source.serial.baud_rate);
  return o;
}

const char* to_string(RadarErrorReason reason) {
  const auto status = static_cast<drivers::TiMmwaveFrameStatus>(reason);
  return status == drivers::TiMmwaveFrameStatus::kOk ? "truncated_frame" : drivers::to_string(status);
}
}  // namespace

struct TiMmwaveRadarStage::Impl {
  Impl(const SourceOptions& source, BoundedQueue& in, PacketPool& p, MeasurementQueue<Stamped<RadarDetections>>& out,
       bool bp, const std::atomic<bool>& st, std::atomic<std::uint64_t>* fd)
      : input(in), pool(p), output(out), back_pressure(bp), stop(st), frames_decoded(fd),
        parser(stream_options(source)) {}

  void process(const PacketSlot& slot) {
    chunks.fetch_add(1, std::memory_order_relaxed);
    bytes.fetch_add(slot.size, std::memory_order_relaxed);
    parser.push(std::span<const std::byte>(slot.data, slot.size), slot.receive_time);
    while (const drivers::TiMmwaveFrame* frame = parser.next()) {
      frames.fetch_add(1, std::memory_order_relaxed);
      if (frames_decoded != nullptr) frames_decoded->fetch_add(1, std::memory_order_relaxed);
      detections.fetch_add(frame->detections.detections.size(), std::memory_order_relaxed);
      const Stamped<RadarDetections> stamped{frame->detections, frame->detections.receive_time, false};
      if (!output.publish(stamped, back_pressure, stop)) lost.fetch_add(1, std::memory_order_relaxed);
    }
    const drivers::TiMmwaveStreamCounters& c = parser.counters();
    garbage.store(c.garbage_bytes, std::memory_order_relaxed);
    truncated.store(c.truncated_frames, std::memory_order_relaxed);
    missed.store(c.missed_frames, std::memory_order_relaxed);
    for (std::size_t i = 1; i < kRadarErrorReasonCount; ++i) {
      if (c.rejected[i] > seen[i]) errors.count(static_cast<RadarErrorReason>(i), c.rejected[i] - seen[i]);
      seen[i] = c.rejected[i];
    }
    if (c.truncated_frames > seen[0]) errors.count(static_cast<RadarErrorReason>(0), c.truncated_frames - seen[0]);
    seen[0] = c.truncated_frames;
  }

  BoundedQueue& input;
  PacketPool& pool;
  MeasurementQueue<Stamped<RadarDetections>>& output;
  bool back_pressure;
  const std::atomic<bool>& stop;
  std::atomic<std::uint64_t>* frames_decoded;
  drivers::TiMmwaveStreamParser parser;
  std::array<std::uint64_t, kRadarErrorReasonCount> seen{};

  ReasonCounters<RadarErrorReason, kRadarErrorReasonCount> errors;
  std::atomic<std::uint64_t> chunks{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> detections{0};
  std::atomic<std::uint64_t> lost{0};
  std::atomic<std::uint64_t> garbage{0};
  std::atomic<std::uint64_t> truncated{0};
  std::atomic<std::uint64_t> missed{0};
};

TiMmwaveRadarStage::TiMmwaveRadarStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                                       MeasurementQueue<Stamped<RadarDetections>>& output, bool back_pressure,
                                       const std::atomic<bool>& stop, std::atomic<std::uint64_t>* frames_decoded)
    : impl_(std::make_unique<Impl>(source, input, pool, output, back_pressure, stop, frames_decoded)) {}

TiMmwaveRadarStage::~TiMmwaveRadarStage() = default;

bool TiMmwaveRadarStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

RadarStageStats TiMmwaveRadarStage::stats() const {
  const Impl& i = *impl_;
  RadarStageStats s;
  s.chunks = i.chunks.load();
  s.bytes = i.bytes.load();
  s.frames = i.frames.load();
  s.detections = i.detections.load();
  s.frames_lost = i.lost.load();
  s.garbage_bytes = i.garbage.load();
  s.truncated_frames = i.truncated.load();
  s.missed_frames = i.missed.load();
  s.decode_errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  return s;
}

}  // namespace cairn::daemon
