#include "cairn/daemon/velodyne_stage.h"

#include <mutex>

#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_position_packet.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"

namespace cairn::daemon {
namespace {
constexpr std::size_t kDataPacketBytes = 1206;
constexpr std::size_t kPositionPacketBytes = 512;

drivers::VelodyneModel model_of(DeviceKind device) {
  switch (device) {
    case DeviceKind::kVelodyneVlp32c: return drivers::VelodyneModel::kVlp32c;
    case DeviceKind::kVelodyneHdl32e: return drivers::VelodyneModel::kHdl32e;
    default: return drivers::VelodyneModel::kVlp16;
  }
}

drivers::VelodyneDecoderOptions decoder_options(const SourceOptions& source) {
  drivers::VelodyneDecoderOptions o;
  if (source.lidar) {
    o.min_range_m = source.lidar->min_range_m;
    o.max_range_m = source.lidar->max_range_m;
  }
  return o;
}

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
}  // namespace

struct VelodyneStage::Impl {
  Impl(const SourceOptions& s, std::uint32_t index, BoundedQueue& in, PacketPool& p, ObjectPool<LidarSweep>& sw,
       BoundedQueue& out, bool bp, const std::atomic<bool>& st)
      : source(s),
        source_index(index),
        input(in),
        pool(p),
        sweeps(sw),
        output(out),
        back_pressure(bp),
        stop(st),
        decoder(drivers::VelodyneCalibration::builtin(model_of(s.device)), decoder_options(s)),
        assembler(sweep_options(s)),
        clock(drivers::VelodyneTimeReconstructor::Mode::kMonotonicUnwrap) {
    points.reserve(drivers::VelodynePacketDecoder::kMaxPointsPerPacket);
  }

  void count_error(const std::string& reason) {
    decode_errors.fetch_add(1, std::memory_order_relaxed);
    std::lock_guard lock(reasons_mutex);  // stage thread vs. stats() reader only; never another hot path
    ++errors_by_reason[reason];
  }

  void hand_over(const PointCloud& cloud) {
    const auto handle = sweeps.acquire();
    if (!handle) {
      sweeps_dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    LidarSweep& sweep = sweeps[*handle];
    sweep.cloud.clear();
    sweep.cloud.frame_time = cloud.frame_time;
    sweep.cloud.frame_id = cloud.frame_id;
    const auto& pos = cloud.positions();
    const auto& t = cloud.time_offsets_ns();
    const auto& in = cloud.intensities();
    const auto& ring = cloud.rings();
    for (std::size_t i = 0; i < cloud.size(); ++i) sweep.cloud.push_back(pos[i], t[i], in[i], ring[i]);
    sweep.source_index = source_index;
    sweep.T_base_sensor = source.T_base_sensor;
    sweep.sequence = sweeps_count.load(std::memory_order_relaxed);
    sweeps_count.fetch_add(1, std::memory_order_relaxed);
    sweep.enqueue_time = monotonic_now();
    if (back_pressure || output.policy() == QueueOverflowPolicy::kNeverDrop) {
      if (!output.push_blocking(*handle, stop)) sweeps.release(*handle);
      return;
    }
    std::uint32_t evicted = BoundedQueue::kNil;
    if (output.push(*handle, evicted) == BoundedQueue::PushOutcome::kPushedEvictedOldest) {
      sweeps.release(evicted);
      sweeps_dropped.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void process(const PacketSlot& slot) {
    const std::span<const std::byte> bytes(slot.data, slot.size);
    if (bytes.size() == kPositionPacketBytes) {
      const auto position = drivers::decode_velodyne_position_packet(bytes);
      if (position) {
        position_packets.fetch_add(1, std::memory_order_relaxed);
      } else {
        count_error("position: " + position.error().message.substr(0, 60));
      }
      return;
    }
    if (bytes.size() != kDataPacketBytes) {
      count_error("unexpected packet size " + std::to_string(bytes.size()));
      return;
    }
    points.clear();
    const auto info = decoder.decode(bytes, drivers::VelodyneReturnSelection::kAll, points);
    if (!info) {
      count_error(info.error().message.substr(0, 60));
      return;
    }
    packets.fetch_add(1, std::memory_order_relaxed);
    points_total.fetch_add(info->points_emitted + info->points_out_of_range, std::memory_order_relaxed);
    points_kept.fetch_add(info->points_emitted, std::memory_order_relaxed);
    last_return_mode.store(info->return_mode, std::memory_order_relaxed);
    last_product_id.store(info->product_id, std::memory_order_relaxed);
    const Time packet_time = clock.reconstruct(info->timestamp_us_past_hour, slot.receive_time);
    assembler.add_packet(packet_time, points, [this](const PointCloud& cloud, const drivers::SweepStats&) {
      hand_over(cloud);
    });
  }

  const SourceOptions& source;
  std::uint32_t source_index;
  BoundedQueue& input;
  PacketPool& pool;
  ObjectPool<LidarSweep>& sweeps;
  BoundedQueue& output;
  bool back_pressure;
  const std::atomic<bool>& stop;
  drivers::VelodynePacketDecoder decoder;
  drivers::SweepAssembler assembler;
  drivers::VelodyneTimeReconstructor clock;
  std::vector<drivers::VelodynePoint> points;

  std::atomic<std::uint64_t> packets{0};
  std::atomic<std::uint64_t> position_packets{0};
  std::atomic<std::uint64_t> points_total{0};
  std::atomic<std::uint64_t> points_kept{0};
  std::atomic<std::uint64_t> sweeps_count{0};
  std::atomic<std::uint64_t> sweeps_dropped{0};
  std::atomic<std::uint64_t> decode_errors{0};
  std::atomic<std::uint32_t> last_return_mode{0};
  std::atomic<std::uint32_t> last_product_id{0};
  mutable std::mutex reasons_mutex;
  std::map<std::string, std::uint64_t> errors_by_reason;
};

VelodyneStage::VelodyneStage(const SourceOptions& source, std::uint32_t source_index, BoundedQueue& input,
                             PacketPool& pool, ObjectPool<LidarSweep>& sweeps,
                             BoundedQueue& output, bool back_pressure, const std::atomic<bool>& stop)
    : impl_(std::make_unique<Impl>(source, source_index, input, pool, sweeps, output, back_pressure, stop)) {}

VelodyneStage::~VelodyneStage() = default;

bool VelodyneStage::poll_once(StageMetrics& metrics) {
  const auto handle = impl_->input.pop();
  if (!handle) return false;
  const Time popped = monotonic_now();
  const PacketSlot& slot = impl_->pool.slot(*handle);
  metrics.handover_latency.record(popped - slot.enqueue_time);
  impl_->process(slot);
  impl_->pool.release(*handle);
  impl_->input.complete();
  metrics.processed.fetch_add(1, std::memory_order_relaxed);
  metrics.processing_latency.record(monotonic_now() - popped);
  return true;
}

LidarStageStats VelodyneStage::stats() const {
  LidarStageStats s;
  s.packets = impl_->packets.load();
  s.position_packets = impl_->position_packets.load();
  s.points = impl_->points_total.load();
  s.points_kept = impl_->points_kept.load();
  s.sweeps = impl_->sweeps_count.load();
  s.sweeps_dropped = impl_->sweeps_dropped.load();
  s.decode_errors = impl_->decode_errors.load();
  s.last_return_mode = impl_->last_return_mode.load();
  s.last_product_id = impl_->last_product_id.load();
  std::lock_guard lock(impl_->reasons_mutex);
  s.errors_by_reason = impl_->errors_by_reason;
  return s;
}

}  // namespace cairn::daemon
