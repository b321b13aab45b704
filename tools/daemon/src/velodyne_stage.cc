#include "cairn/daemon/velodyne_stage.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "cairn/core/device_clock_model.h"
#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/published_clock_stats.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/daemon/sweep_output.h"
#include "cairn/daemon/velodyne_source_options.h"
#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/drivers/velodyne/actuator_angle_model.h"
#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"

namespace cairn::daemon {
namespace {
constexpr std::size_t kDataPacketBytes = 1206;
constexpr std::size_t kPositionPacketBytes = 512;
// The sweep still open at the end of the stream is handed over when it covers at least this share of
// its angle range (a sweep short of its last packets is still a sweep; a sliver is not).
constexpr double kMinFinalSweepCoverage = 0.95;

drivers::SweepAssemblerOptions sweep_options(const SourceOptions& source) {
  drivers::SweepAssemblerOptions o;
  o.frame_id = source.name;
  o.capacity_points = 200000;
  if (source.lidar) {
    if (source.lidar->sweep_cut == "time") {
      o.cut = drivers::SweepAssemblerOptions::Cut::kTimeWindow;
      o.time_window = Duration::seconds(source.lidar->sweep_window_s);
    }
    o.cut_azimuth_deg = source.lidar->sweep_cut_azimuth_deg;
  }
  return o;
}

drivers::ActuatorAngleModelOptions angle_options(const ActuatedMountOptions& mount) {
  drivers::ActuatorAngleModelOptions o;
  o.nominal_rate_hz = mount.nominal_rate_hz;
  return o;
}

struct Actuated {
  explicit Actuated(const SourceOptions& s)
      : mount(*s.actuated_mount), assembler(actuated_sweep_options(s)), angles(angle_options(*s.actuated_mount)) {}
  const ActuatedMountOptions mount;  // a copy: the stage must not depend on the caller's profile lifetime
  drivers::ActuatedSweepAssembler assembler;
  drivers::ActuatorAngleModel angles;
  std::optional<Time> start;  // constant_speed: θ = 0 here
};
}  // namespace

const char* to_string(VelodyneErrorReason reason) {
  switch (reason) {
    case VelodyneErrorReason::kPositionPacket: return "position_packet_rejected";
    case VelodyneErrorReason::kUnexpectedSize: return "unexpected_packet_size";
    case VelodyneErrorReason::kDataPacket: return "data_packet_rejected";
  }
  return "unknown";
}

struct VelodyneStage::Impl {
  Impl(const SourceOptions& s, std::uint32_t index, BoundedQueue& in, PacketPool& p, ObjectPool<LidarSweep>& sw,
       BoundedQueue& out, bool bp, const std::atomic<bool>& st, ActuatorAngleFeed* feed)
      : source(s),
        input(in),
        pool(p),
        output(sw, out, bp, st, index),
        decoder(drivers::VelodyneCalibration::builtin(velodyne_model(s.device)), velodyne_decoder_options(s)),
        assembler(sweep_options(s)),
        unwrap(drivers::VelodyneTimeReconstructor::Mode::kMonotonicUnwrap),
        angle_feed(feed) {
    points.reserve(drivers::VelodynePacketDecoder::kMaxPointsPerPacket);
    if (s.actuated_mount) actuated.emplace(s);
  }

  void hand_over(const PointCloud& cloud, const Rigid3d& T_base_sensor) {
    LidarSweep* sweep = output.begin();
    if (sweep == nullptr) return;
    sweep->cloud.frame_time = cloud.frame_time;
    sweep->cloud.frame_id = cloud.frame_id;
    const auto& pos = cloud.positions();
    const auto& t = cloud.time_offsets_ns();
    const auto& in = cloud.intensities();
    const auto& ring = cloud.rings();
    for (std::size_t i = 0; i < cloud.size(); ++i) sweep->cloud.push_back(pos[i], t[i], in[i], ring[i]);
    output.commit(T_base_sensor);
  }

  void publish_clock_stats() { clock_stats.store(clock.stats()); }

  void take_feed_events() {
    if (angle_feed == nullptr) return;
    ActuatorEvent event;
    while (angle_feed->pop(event)) {
      if (event.kind == ActuatorEvent::Kind::kIndexPulse) {
        (void)actuated->angles.add_index_pulse(event.time);  // rejections are counted by the model
      } else {
        (void)actuated->angles.add_encoder_sample(event.time, event.angle_rad);
      }
    }
  }

  void add_actuated(Time packet_time) {
    Actuated& a = *actuated;
    if (a.mount.angle_source == "constant_speed") {
      if (!a.start) a.start = packet_time;
      const double angle = 2.0 * std::numbers::pi * a.mount.nominal_rate_hz * (packet_time - *a.start).to_seconds();
      (void)a.angles.add_encoder_sample(packet_time, angle);  // a repeated time is rejected and counted
    } else {
      take_feed_events();
    }
    a.assembler.add_packet(packet_time, points, a.angles,
                           [this](const PointCloud& cloud, const drivers::ActuatedSweepStats&) {
                             hand_over(cloud, Rigid3d());
                           });
    publish_actuated_stats();
  }

  // End of stream: the points still waiting for a later index pulse (up to a turn of them) are placed
  // with the extrapolated angle, the sweeps they complete are handed over, and the open one too if it
  // is nearly complete.
  void finish_actuated() {
    Actuated& a = *actuated;
    if (a.mount.angle_source != "constant_speed") take_feed_events();
    const double span = 2.0 * std::numbers::pi * a.mount.sweep_turns;
    a.assembler.flush(a.angles, [this, span](const PointCloud& cloud, const drivers::ActuatedSweepStats& stats) {
      if (stats.partial && std::abs(stats.last_angle_rad - stats.first_angle_rad) < kMinFinalSweepCoverage * span) {
        partial_sweeps_discarded.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      hand_over(cloud, Rigid3d());
    });
    publish_actuated_stats();
  }

  void publish_actuated_stats() {
    const Actuated& a = *actuated;
    const drivers::ActuatorAngleStats& st = a.angles.stats();
    points_without_angle.store(a.assembler.dropped_without_angle(), std::memory_order_relaxed);
    pulses_accepted.store(st.pulses_accepted, std::memory_order_relaxed);
    pulses_rejected.store(st.pulses_rejected, std::memory_order_relaxed);
    encoder_samples.store(st.encoder_samples, std::memory_order_relaxed);
    encoder_rejected.store(st.encoder_rejected, std::memory_order_relaxed);
    actuator_period_s.store(a.angles.period_s(), std::memory_order_relaxed);
  }

  void process(const PacketSlot& slot) {
    const std::span<const std::byte> bytes(slot.data, slot.size);
    if (bytes.size() == kPositionPacketBytes) {
      const auto position = drivers::decode_velodyne_position_packet(bytes);
      if (position) {
        position_packets.fetch_add(1, std::memory_order_relaxed);
      } else {
        errors.count(VelodyneErrorReason::kPositionPacket);
      }
      return;
    }
    if (bytes.size() != kDataPacketBytes) {
      errors.count(VelodyneErrorReason::kUnexpectedSize);
      return;
    }
    points.clear();
    const auto info = decoder.decode(bytes, drivers::VelodyneReturnSelection::kAll, points);
    if (!info) {
      errors.count(VelodyneErrorReason::kDataPacket);
      return;
    }
    packets.fetch_add(1, std::memory_order_relaxed);
    points_total.fetch_add(info->points_emitted + info->points_out_of_range, std::memory_order_relaxed);
    points_kept.fetch_add(info->points_emitted, std::memory_order_relaxed);
    last_return_mode.store(info->return_mode, std::memory_order_relaxed);
    last_product_id.store(info->product_id, std::memory_order_relaxed);
    // Device counter, unwrapped, then mapped to host time by the clock model.
    const Time device_time = unwrap.reconstruct(info->timestamp_us_past_hour, slot.receive_time);
    clock.observe(device_time, slot.receive_time);
    const Time packet_time = clock.to_host(device_time).value_or(slot.receive_time);
    publish_clock_stats();
    if (actuated) {
      add_actuated(packet_time);
      return;
    }
    assembler.add_packet(packet_time, points, [this](const PointCloud& cloud, const drivers::SweepStats&) {
      hand_over(cloud, source.T_base_sensor);
    });
  }

  const SourceOptions& source;
  BoundedQueue& input;
  PacketPool& pool;
  SweepOutput output;
  drivers::VelodynePacketDecoder decoder;
  drivers::SweepAssembler assembler;
  drivers::VelodyneTimeReconstructor unwrap;
  DeviceClockModel clock;
  ActuatorAngleFeed* angle_feed;
  std::optional<Actuated> actuated;
  std::vector<drivers::VelodynePoint> points;

  std::atomic<std::uint64_t> packets{0};
  std::atomic<std::uint64_t> position_packets{0};
  std::atomic<std::uint64_t> points_total{0};
  std::atomic<std::uint64_t> points_kept{0};
  std::atomic<std::uint32_t> last_return_mode{0};
  std::atomic<std::uint32_t> last_product_id{0};
  ReasonCounters<VelodyneErrorReason, kVelodyneErrorReasonCount> errors;
  PublishedClockStats clock_stats;
  std::atomic<std::uint64_t> points_without_angle{0};
  std::atomic<std::uint64_t> pulses_accepted{0};
  std::atomic<std::uint64_t> pulses_rejected{0};
  std::atomic<std::uint64_t> encoder_samples{0};
  std::atomic<std::uint64_t> encoder_rejected{0};
  std::atomic<double> actuator_period_s{0.0};
  std::atomic<std::uint64_t> partial_sweeps_discarded{0};
};

VelodyneStage::VelodyneStage(const SourceOptions& source, std::uint32_t source_index, BoundedQueue& input,
                             PacketPool& pool, ObjectPool<LidarSweep>& sweeps,
                             BoundedQueue& output, bool back_pressure, const std::atomic<bool>& stop,
                             ActuatorAngleFeed* angle_feed)
    : impl_(std::make_unique<Impl>(source, source_index, input, pool, sweeps, output, back_pressure, stop,
                                   angle_feed)) {}

VelodyneStage::~VelodyneStage() = default;

bool VelodyneStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

void VelodyneStage::finish() {
  if (impl_->actuated) impl_->finish_actuated();
}

LidarStageStats VelodyneStage::stats() const {
  LidarStageStats s;
  s.packets = impl_->packets.load();
  s.position_packets = impl_->position_packets.load();
  s.points = impl_->points_total.load();
  s.points_kept = impl_->points_kept.load();
  s.sweeps = impl_->output.sweeps();
  s.sweeps_dropped = impl_->output.dropped();
  s.decode_errors = impl_->errors.total();
  s.errors_by_reason = impl_->errors.by_name();
  s.last_return_mode = impl_->last_return_mode.load();
  s.last_product_id = impl_->last_product_id.load();
  impl_->clock_stats.copy_to(s);
  s.actuated = impl_->actuated.has_value();
  s.points_without_angle = impl_->points_without_angle.load();
  s.angle_pulses_accepted = impl_->pulses_accepted.load();
  s.angle_pulses_rejected = impl_->pulses_rejected.load();
  s.angle_encoder_samples = impl_->encoder_samples.load();
  s.angle_encoder_rejected = impl_->encoder_rejected.load();
  s.actuator_period_s = impl_->actuator_period_s.load();
  s.partial_sweeps_discarded = impl_->partial_sweeps_discarded.load();
  return s;
}

}  // namespace cairn::daemon
