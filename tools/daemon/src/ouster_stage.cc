#include "cairn/daemon/ouster_stage.h"

#include <stdexcept>

#include "cairn/core/device_clock_model.h"
#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/daemon/sweep_output.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_packet_format.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"
#include "cairn/drivers/ouster/ouster_xyz.h"

namespace cairn::daemon {

const char* to_string(OusterErrorReason reason) {
  switch (reason) {
    case OusterErrorReason::kRejectedPacket: return "rejected_packet";
    case OusterErrorReason::kReorderedPacket: return "reordered_packet";
    case OusterErrorReason::kInitIdChange: return "init_id_change";
  }
  return "unknown";
}

namespace {
drivers::OusterMetadata load_metadata(const SourceOptions& source) {
  if (!source.ouster) {
    throw std::runtime_error("source '" + source.name + "': no ouster.metadata_path, cannot decode Ouster packets");
  }
  try {
    return drivers::load_ouster_metadata(source.ouster->metadata_path);
  } catch (const std::exception& e) {
    throw std::runtime_error("source '" + source.name + "': " + e.what());
  }
}

drivers::OusterPacketFormat format_of(const SourceOptions& source, const drivers::OusterMetadata& metadata) {
  auto format = drivers::OusterPacketFormat::from_metadata(metadata);
  if (!format) {
    throw std::runtime_error("source '" + source.name + "': " + source.ouster->metadata_path.string() + ": " +
                             format.error().message);
  }
  return *format;
}
}  // namespace

struct OusterStage::Impl {
  Impl(const SourceOptions& s, std::uint32_t index, std::uint16_t data_stream, BoundedQueue& in, PacketPool& p,
       ObjectPool<LidarSweep>& sw, BoundedQueue& out, bool bp, const std::atomic<bool>& st)
      : source(s),
        data_stream_id(data_stream),
        input(in),
        pool(p),
        output(sw, out, bp, st, index),
        metadata(load_metadata(s)),
        format(format_of(s, metadata)),
        batcher(format, metadata.columns_per_frame),
        lut(metadata),
        min_range_mm(static_cast<std::uint32_t>((s.lidar ? s.lidar->min_range_m : 0.0) * 1000.0)),
        max_range_mm(static_cast<std::uint32_t>(std::min(4.0e6, (s.lidar ? s.lidar->max_range_m : 1000.0) * 1000.0))) {}

  void observe_clock(std::span<const std::byte> packet, Time receive_time) {
    // The newest valid column of the packet was measured just before the packet was sent.
    for (int c = format.columns_per_packet() - 1; c >= 0; --c) {
      const drivers::OusterColumnHeader h = format.column_header(packet, c);
      if (!h.valid() || h.timestamp_ns == 0) continue;
      clock.observe(Time::from_ns(static_cast<std::int64_t>(h.timestamp_ns)), receive_time);
      return;
    }
  }

  void process(const PacketSlot& slot) {
    if (slot.stream_id != data_stream_id) {
      other_packets.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::span<const std::byte> packet(slot.data, slot.size);
    const std::uint64_t reordered_before = batcher.stats().packets_reordered_dropped;
    const std::uint64_t init_before = batcher.stats().init_id_changes;
    auto result = batcher.add_packet(packet);
    if (!result) {
      errors.count(OusterErrorReason::kRejectedPacket);
      return;
    }
    if (batcher.stats().packets_reordered_dropped > reordered_before) errors.count(OusterErrorReason::kReorderedPacket);
    if (batcher.stats().init_id_changes > init_before) errors.count(OusterErrorReason::kInitIdChange);
    packets.fetch_add(1, std::memory_order_relaxed);
    observe_clock(packet, slot.receive_time);
    publish_clock_stats();
    if (*result) hand_over(std::move(**result));
  }

  void hand_over(drivers::OusterLidarScan&& scan) {
    frames.fetch_add(1, std::memory_order_relaxed);
    if (!scan.complete(metadata.column_window[0], metadata.column_window[1])) {
      incomplete_frames.fetch_add(1, std::memory_order_relaxed);
    }
    const std::vector<std::uint32_t>* range = scan.field(drivers::OusterField::kRange);
    const std::vector<std::uint32_t>* signal = scan.field(drivers::OusterField::kSignal);
    if (signal == nullptr) signal = scan.field(drivers::OusterField::kReflectivity);
    LidarSweep* sweep = range != nullptr ? output.begin() : nullptr;
    if (sweep != nullptr) {
      PointCloud& cloud = sweep->cloud;
      cloud.frame_id = source.name;
      bool have_frame_time = false;
      std::uint64_t all = 0;
      std::uint64_t kept = 0;
      const int w = scan.width;
      const int h = scan.height;
      for (int m = 0; m < w; ++m) {
        const std::size_t col = static_cast<std::size_t>(m);
        if ((scan.status[col] & 1U) == 0 || scan.timestamp_ns[col] == 0) continue;
        const Time device = Time::from_ns(static_cast<std::int64_t>(scan.timestamp_ns[col]));
        const Time t = clock.to_host(device).value_or(device);
        if (!have_frame_time) {
          cloud.frame_time = t;
          have_frame_time = true;
        }
        const std::int64_t offset = (t - cloud.frame_time).ns();
        for (int row = 0; row < h; ++row) {
          const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(w) + col;
          const std::uint32_t r = (*range)[i];
          if (r == 0) continue;
          ++all;
          if (r < min_range_mm || r > max_range_mm) continue;
          ++kept;
          const auto p = lut.point(row, m, r);
          const float intensity = signal != nullptr ? static_cast<float>((*signal)[i]) : 0.0F;
          cloud.push_back(Eigen::Vector3f(p[0], p[1], p[2]), offset, intensity, static_cast<std::uint16_t>(h - 1 - row));
        }
      }
      points.fetch_add(all, std::memory_order_relaxed);
      points_kept.fetch_add(kept, std::memory_order_relaxed);
      output.commit(source.T_base_sensor);
    }
    batcher.recycle(std::move(scan));
  }

  void publish_clock_stats() {
    const DeviceClockModelStats c = clock.stats();
    clock_offset_ns.store(c.offset_ns, std::memory_order_relaxed);
    clock_drift_ppm.store(c.drift_ppm, std::memory_order_relaxed);
    clock_resets.store(c.resets, std::memory_order_relaxed);
    clock_outliers.store(c.outliers, std::memory_order_relaxed);
  }

  const SourceOptions& source;
  std::uint16_t data_stream_id;
  BoundedQueue& input;
  PacketPool& pool;
  SweepOutput output;
  drivers::OusterMetadata metadata;
  drivers::OusterPacketFormat format;
  drivers::OusterScanBatcher batcher;
  drivers::OusterXyzLut lut;
  std::uint32_t min_range_mm;
  std::uint32_t max_range_mm;
  DeviceClockModel clock;

  ReasonCounters<OusterErrorReason, kOusterErrorReasonCount> errors;
  std::atomic<std::uint64_t> packets{0};
  std::atomic<std::uint64_t> other_packets{0};
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> incomplete_frames{0};
  std::atomic<std::uint64_t> points{0};
  std::atomic<std::uint64_t> points_kept{0};
  std::atomic<double> clock_offset_ns{0.0};
  std::atomic<double> clock_drift_ppm{0.0};
  std::atomic<std::uint64_t> clock_resets{0};
  std::atomic<std::uint64_t> clock_outliers{0};
};

OusterStage::OusterStage(const SourceOptions& source, std::uint32_t source_index, std::uint16_t data_stream_id,
                         BoundedQueue& input, PacketPool& pool, ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
                         bool back_pressure, const std::atomic<bool>& stop)
    : impl_(std::make_unique<Impl>(source, source_index, data_stream_id, input, pool, sweeps, output, back_pressure,
                                   stop)) {}

OusterStage::~OusterStage() = default;

bool OusterStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

void OusterStage::finish() {
  if (auto scan = impl_->batcher.flush()) impl_->hand_over(std::move(*scan));
}

OusterStageStats OusterStage::stats() const {
  const Impl& i = *impl_;
  OusterStageStats s;
  s.packets = i.packets.load();
  s.other_packets = i.other_packets.load();
  s.frames = i.frames.load();
  s.incomplete_frames = i.incomplete_frames.load();
  s.points = i.points.load();
  s.points_kept = i.points_kept.load();
  s.sweeps = i.output.sweeps();
  s.sweeps_dropped = i.output.dropped();
  s.decode_errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  s.clock_offset_ns = i.clock_offset_ns.load();
  s.clock_drift_ppm = i.clock_drift_ppm.load();
  s.clock_resets = i.clock_resets.load();
  s.clock_outliers = i.clock_outliers.load();
  return s;
}

}  // namespace cairn::daemon
