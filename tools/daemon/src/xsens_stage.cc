#include "cairn/daemon/xsens_stage.h"

#include "cairn/core/device_clock_model.h"
#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/published_clock_stats.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"

namespace cairn::daemon {

const char* to_string(XsensErrorReason reason) {
  switch (reason) {
    case XsensErrorReason::kBadBusId: return "bad_bus_id";
    case XsensErrorReason::kBadExtendedLength: return "bad_extended_length";
    case XsensErrorReason::kBadChecksum: return "bad_checksum";
    case XsensErrorReason::kTruncatedAtEnd: return "truncated_at_end";
    case XsensErrorReason::kMtData2Truncated: return "mtdata2_truncated";
    case XsensErrorReason::kMtData2BadSize: return "mtdata2_bad_size";
    case XsensErrorReason::kMtData2Duplicate: return "mtdata2_duplicate";
    case XsensErrorReason::kDeviceError: return "device_error";
  }
  return "unknown";
}

namespace {
XsensErrorReason reason_of(drivers::XbusRejectReason r) {
  switch (r) {
    case drivers::XbusRejectReason::kBadBusId: return XsensErrorReason::kBadBusId;
    case drivers::XbusRejectReason::kBadExtendedLength: return XsensErrorReason::kBadExtendedLength;
    case drivers::XbusRejectReason::kBadChecksum: return XsensErrorReason::kBadChecksum;
    case drivers::XbusRejectReason::kTruncatedAtEnd: return XsensErrorReason::kTruncatedAtEnd;
  }
  return XsensErrorReason::kBadChecksum;
}
}  // namespace

struct XsensStage::Impl final : drivers::XbusFrameSink {
  Impl(BoundedQueue& in, PacketPool& p, MeasurementQueue<Stamped<ImuSample>>& out, bool bp,
       const std::atomic<bool>& st, std::atomic<std::uint64_t>* fd)
      : input(in), pool(p), output(out), back_pressure(bp), stop(st), frames_decoded(fd) {}

  void on_frame(const drivers::XbusFrame& frame) override {
    frames.fetch_add(1, std::memory_order_relaxed);
    if (frame.mid == drivers::xbus_mid::kError) {
      errors.count(XsensErrorReason::kDeviceError);
      return;
    }
    if (frame.mid != drivers::xbus_mid::kMtData2) {
      other_frames.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    mtdata2.fetch_add(1, std::memory_order_relaxed);
    if (frames_decoded != nullptr) frames_decoded->fetch_add(1, std::memory_order_relaxed);
    const drivers::XsensMtData2Report report = drivers::decode_xsens_mtdata2(frame.payload, message);
    if (report.truncated) errors.count(XsensErrorReason::kMtData2Truncated);
    if (report.bad_size_packets > 0) errors.count(XsensErrorReason::kMtData2BadSize, report.bad_size_packets);
    if (report.duplicate_packets > 0) errors.count(XsensErrorReason::kMtData2Duplicate, report.duplicate_packets);
    if (report.unknown_packets > 0) unknown_packets.fetch_add(report.unknown_packets, std::memory_order_relaxed);
    std::optional<ImuSample> sample = drivers::to_imu_sample(message, receive_time, &unwrapper);
    if (!sample) {
      without_imu.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    Stamped<ImuSample> stamped{*sample, receive_time, false};
    if (sample->device_time) {
      clock.observe(*sample->device_time, receive_time);
      if (const auto host = clock.to_host(*sample->device_time)) {
        stamped.time = *host;
        stamped.from_device_clock = true;
      }
    }
    if (output.publish(stamped, back_pressure, stop)) {
      imu_samples.fetch_add(1, std::memory_order_relaxed);
    } else {
      imu_lost.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void on_rejection(const drivers::XbusRejection& rejection) override { errors.count(reason_of(rejection.reason)); }

  void publish_counters() {
    skipped_bytes.store(parser.counters().bytes_skipped, std::memory_order_relaxed);
    clock_stats.store(clock.stats());
  }

  BoundedQueue& input;
  PacketPool& pool;
  MeasurementQueue<Stamped<ImuSample>>& output;
  bool back_pressure;
  const std::atomic<bool>& stop;
  std::atomic<std::uint64_t>* frames_decoded;
  drivers::XbusFrameParser parser;
  drivers::XsensSampleTimeUnwrapper unwrapper;
  drivers::XsensMtData2 message;
  DeviceClockModel clock;
  Time receive_time;  // of the chunk being parsed

  ReasonCounters<XsensErrorReason, kXsensErrorReasonCount> errors;
  std::atomic<std::uint64_t> chunks{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> mtdata2{0};
  std::atomic<std::uint64_t> other_frames{0};
  std::atomic<std::uint64_t> skipped_bytes{0};
  std::atomic<std::uint64_t> unknown_packets{0};
  std::atomic<std::uint64_t> without_imu{0};
  std::atomic<std::uint64_t> imu_samples{0};
  std::atomic<std::uint64_t> imu_lost{0};
  PublishedClockStats clock_stats;
};

XsensStage::XsensStage(const SourceOptions& /*source*/, BoundedQueue& input, PacketPool& pool,
                       MeasurementQueue<Stamped<ImuSample>>& output, bool back_pressure, const std::atomic<bool>& stop,
                       std::atomic<std::uint64_t>* frames_decoded)
    : impl_(std::make_unique<Impl>(input, pool, output, back_pressure, stop, frames_decoded)) {}

XsensStage::~XsensStage() = default;

bool XsensStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->receive_time = slot.receive_time;
    impl_->chunks.fetch_add(1, std::memory_order_relaxed);
    impl_->bytes.fetch_add(slot.size, std::memory_order_relaxed);
    impl_->parser.feed(std::span<const std::byte>(slot.data, slot.size), *impl_);
    impl_->publish_counters();
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

void XsensStage::finish() {
  impl_->parser.finish(*impl_);
  impl_->publish_counters();
}

XsensStageStats XsensStage::stats() const {
  XsensStageStats s;
  const Impl& i = *impl_;
  s.chunks = i.chunks.load();
  s.bytes = i.bytes.load();
  s.frames = i.frames.load();
  s.mtdata2 = i.mtdata2.load();
  s.other_frames = i.other_frames.load();
  s.skipped_bytes = i.skipped_bytes.load();
  s.unknown_packets = i.unknown_packets.load();
  s.without_imu = i.without_imu.load();
  s.imu_samples = i.imu_samples.load();
  s.imu_samples_lost = i.imu_lost.load();
  s.decode_errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  i.clock_stats.copy_to(s);
  return s;
}

}  // namespace cairn::daemon
