#include "cairn/daemon/ouster_stage.h"

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "cairn/core/device_clock_model.h"
#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/published_clock_stats.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/daemon/sweep_output.h"
#include "cairn/drivers/ouster/ouster_imu_packet.h"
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

const char* to_string(OusterImuErrorReason reason) {
  switch (reason) {
    case OusterImuErrorReason::kBadSize: return "imu_bad_size";
    case OusterImuErrorReason::kBadPacketType: return "imu_bad_packet_type";
    case OusterImuErrorReason::kInvalidMeasurement: return "imu_invalid_measurement";
    case OusterImuErrorReason::kNonFiniteValue: return "imu_non_finite_value";
    case OusterImuErrorReason::kImplausibleValue: return "imu_implausible_value";
    case OusterImuErrorReason::kZeroTimestamp: return "imu_zero_timestamp";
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

// Lidar: packets through the scan batcher, frames through the XYZ table into sweeps.
struct LidarDecoder {
  LidarDecoder(const SourceOptions& s, std::uint32_t index, ObjectPool<LidarSweep>& sw, BoundedQueue& out, bool bp,
               const std::atomic<bool>& st)
      : source(s),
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

  void publish_clock_stats() { clock_stats.store(clock.stats()); }

  const SourceOptions& source;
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
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> incomplete_frames{0};
  std::atomic<std::uint64_t> points{0};
  std::atomic<std::uint64_t> points_kept{0};
  PublishedClockStats clock_stats;
};

// Far beyond the ranges of every OS IMU (accelerometer up to ±16 g, gyro up to ±2000 deg/s): a value past
// these is a corrupted packet, not motion.
constexpr double kMaxAcceleration_m_s2 = 50.0 * drivers::kStandardGravity_m_s2;
constexpr double kMaxAngularVelocity_rad_s = 5000.0 * std::numbers::pi / 180.0;
constexpr std::size_t kLegacyImuPacketBytes = 48;
constexpr std::size_t kNmeaImuFixedBytes = 32 + 100 + 32;  // header + NMEA block + footer
constexpr std::size_t kNmeaImuMeasurementBytes = 36;

// For an IMU-only source (no metadata): identity imu_to_sensor rotation, profile from the packet size.
drivers::OusterMetadata imu_only_metadata() {
  drivers::OusterMetadata m;
  m.imu_to_sensor_transform = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  m.udp_profile_imu = drivers::OusterImuProfile::kUnknown;
  return m;
}

bool all_finite(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
double length(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// IMU: packets to ImuSamples in the sensor frame, host-stamped through the IMU's own clock model.
struct ImuDecoder {
  ImuDecoder(drivers::OusterMetadata md, MeasurementQueue<Stamped<ImuSample>>& out, bool bp,
             const std::atomic<bool>& st)
      : metadata(std::move(md)), output(out), back_pressure(bp), stop(st) {}

  void process(std::span<const std::byte> packet, Time receive_time) {
    packets.fetch_add(1, std::memory_order_relaxed);
    drivers::OusterImuProfile profile = metadata.udp_profile_imu;
    if (profile == drivers::OusterImuProfile::kUnknown) {
      profile = packet.size() == kLegacyImuPacketBytes ? drivers::OusterImuProfile::kLegacy
                                                       : drivers::OusterImuProfile::kAccel32Gyro32Nmea;
    }
    if (profile == drivers::OusterImuProfile::kLegacy) {
      const auto m = drivers::decode_ouster_legacy_imu_packet(packet);
      if (!m) {  // its only error is the size
        errors.count(OusterImuErrorReason::kBadSize);
        return;
      }
      emit(*m, receive_time);
    } else {
      if (packet.size() < kNmeaImuFixedBytes || (packet.size() - kNmeaImuFixedBytes) % kNmeaImuMeasurementBytes != 0) {
        errors.count(OusterImuErrorReason::kBadSize);
        return;
      }
      const auto decoded = drivers::decode_ouster_nmea_imu_packet(packet);
      if (!decoded) {  // the size is right, so the packet type is not IMU
        errors.count(OusterImuErrorReason::kBadPacketType);
        return;
      }
      for (const drivers::OusterImuMeasurement& m : decoded->measurements) {
        if (!m.valid) {
          errors.count(OusterImuErrorReason::kInvalidMeasurement);
          continue;
        }
        emit(m, receive_time);
      }
    }
    publish_clock_stats();
  }

  void emit(const drivers::OusterImuMeasurement& m, Time receive_time) {
    if (!all_finite(m.acceleration_m_s2) || !all_finite(m.angular_velocity_rad_s)) {
      errors.count(OusterImuErrorReason::kNonFiniteValue);
      return;
    }
    if (length(m.acceleration_m_s2) > kMaxAcceleration_m_s2 ||
        length(m.angular_velocity_rad_s) > kMaxAngularVelocity_rad_s) {
      errors.count(OusterImuErrorReason::kImplausibleValue);
      return;
    }
    if (m.timestamp_ns == 0) {
      errors.count(OusterImuErrorReason::kZeroTimestamp);
      return;
    }
    const ImuSample sample = drivers::to_sensor_frame(m, metadata, receive_time);
    Stamped<ImuSample> stamped{sample, receive_time, false};
    clock.observe(*sample.device_time, receive_time);
    if (const auto host = clock.to_host(*sample.device_time)) {
      stamped.time = *host;
      stamped.from_device_clock = true;
    }
    if (output.publish(stamped, back_pressure, stop)) {
      samples.fetch_add(1, std::memory_order_relaxed);
    } else {
      lost.fetch_add(1, std::memory_order_relaxed);
    }
    observe_magnitudes(sample);
  }

  // Magnitudes of the decoded samples, for the summary's plausibility figures (stage thread only writes).
  void observe_magnitudes(const ImuSample& sample) {
    const double a = sample.linear_acceleration_m_s2.norm();
    const double w = sample.angular_velocity_rad_s.norm();
    ++magnitude_samples;
    acceleration_norm_sum += a;
    acceleration_norm_mean.store(acceleration_norm_sum / static_cast<double>(magnitude_samples),
                                 std::memory_order_relaxed);
    if (magnitude_samples == 1 || a < acceleration_norm_min.load(std::memory_order_relaxed)) {
      acceleration_norm_min.store(a, std::memory_order_relaxed);
    }
    if (a > acceleration_norm_max.load(std::memory_order_relaxed)) {
      acceleration_norm_max.store(a, std::memory_order_relaxed);
    }
    if (w > angular_rate_max.load(std::memory_order_relaxed)) angular_rate_max.store(w, std::memory_order_relaxed);
  }

  void publish_clock_stats() { clock_stats.store(clock.stats()); }

  OusterImuStageStats stats() const {
    OusterImuStageStats s;
    s.packets = packets.load();
    s.samples = samples.load();
    s.samples_lost = lost.load();
    s.decode_errors = errors.total();
    s.errors_by_reason = errors.by_name();
    clock_stats.copy_to(s);
    s.acceleration_norm_min_m_s2 = acceleration_norm_min.load();
    s.acceleration_norm_mean_m_s2 = acceleration_norm_mean.load();
    s.acceleration_norm_max_m_s2 = acceleration_norm_max.load();
    s.angular_rate_max_rad_s = angular_rate_max.load();
    return s;
  }

  drivers::OusterMetadata metadata;
  MeasurementQueue<Stamped<ImuSample>>& output;
  bool back_pressure;
  const std::atomic<bool>& stop;
  DeviceClockModel clock;

  ReasonCounters<OusterImuErrorReason, kOusterImuErrorReasonCount> errors;
  std::atomic<std::uint64_t> packets{0};
  std::atomic<std::uint64_t> samples{0};
  std::atomic<std::uint64_t> lost{0};
  std::uint64_t magnitude_samples = 0;
  double acceleration_norm_sum = 0.0;
  std::atomic<double> acceleration_norm_min{0.0};
  std::atomic<double> acceleration_norm_mean{0.0};
  std::atomic<double> acceleration_norm_max{0.0};
  std::atomic<double> angular_rate_max{0.0};
  PublishedClockStats clock_stats;
};

}  // namespace

// Routes the source's packets by stream: data to the lidar decoder, imu to the IMU decoder.
struct OusterStage::Impl {
  Impl(BoundedQueue& in, PacketPool& p) : input(in), pool(p) {}

  void process(const PacketSlot& slot) {
    if (lidar && slot.stream_id == data_stream_id) {
      lidar->process(slot);
    } else if (imu && slot.stream_id == imu_stream_id) {
      imu->process(std::span<const std::byte>(slot.data, slot.size), slot.receive_time);
    } else {
      other_packets.fetch_add(1, std::memory_order_relaxed);
    }
  }

  std::uint64_t errors_total() const { return (lidar ? lidar->errors.total() : 0) + (imu ? imu->errors.total() : 0); }

  BoundedQueue& input;
  PacketPool& pool;
  std::uint16_t data_stream_id = 0;
  std::uint16_t imu_stream_id = 0;
  std::optional<LidarDecoder> lidar;
  std::optional<ImuDecoder> imu;
  std::atomic<std::uint64_t> other_packets{0};
};

OusterStage::OusterStage(const SourceOptions& source, std::uint32_t source_index, std::uint16_t data_stream_id,
                         BoundedQueue& input, PacketPool& pool, ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
                         bool back_pressure, const std::atomic<bool>& stop, std::optional<std::uint16_t> imu_stream_id,
                         MeasurementQueue<Stamped<ImuSample>>* imu_output)
    : impl_(std::make_unique<Impl>(input, pool)) {
  impl_->data_stream_id = data_stream_id;
  impl_->lidar.emplace(source, source_index, sweeps, output, back_pressure, stop);
  if (imu_stream_id && imu_output != nullptr) {
    impl_->imu_stream_id = *imu_stream_id;
    impl_->imu.emplace(impl_->lidar->metadata, *imu_output, back_pressure, stop);
  }
}

OusterStage::OusterStage(const SourceOptions& /*source*/, std::uint16_t imu_stream_id, BoundedQueue& input,
                         PacketPool& pool, MeasurementQueue<Stamped<ImuSample>>& imu_output, bool back_pressure,
                         const std::atomic<bool>& stop)
    : impl_(std::make_unique<Impl>(input, pool)) {
  impl_->imu_stream_id = imu_stream_id;
  impl_->imu.emplace(imu_only_metadata(), imu_output, back_pressure, stop);
}

OusterStage::~OusterStage() = default;

bool OusterStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors_total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors_total() - before, std::memory_order_relaxed);
  });
}

void OusterStage::finish() {
  if (!impl_->lidar) return;
  if (auto scan = impl_->lidar->batcher.flush()) impl_->lidar->hand_over(std::move(*scan));
}

OusterStageStats OusterStage::stats() const {
  const Impl& impl = *impl_;
  OusterStageStats s;
  s.other_packets = impl.other_packets.load();
  if (impl.lidar) {
    const LidarDecoder& i = *impl.lidar;
    s.packets = i.packets.load();
    s.frames = i.frames.load();
    s.incomplete_frames = i.incomplete_frames.load();
    s.points = i.points.load();
    s.points_kept = i.points_kept.load();
    s.sweeps = i.output.sweeps();
    s.sweeps_dropped = i.output.dropped();
    s.decode_errors = i.errors.total();
    s.errors_by_reason = i.errors.by_name();
    i.clock_stats.copy_to(s);
  }
  if (impl.imu) {
    s.has_imu = true;
    s.imu = impl.imu->stats();
  }
  return s;
}

}  // namespace cairn::daemon
