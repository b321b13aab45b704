#include "cairn/daemon/mapping_stage.h"
#include <limits>

#include "cairn/core/logging.h"
#include "cairn/mapping/point_cloud_ply.h"

namespace cairn::daemon {
namespace {
mapping::VoxelAccumulatorOptions accumulator_options(const MappingOptions& options) {
  mapping::VoxelAccumulatorOptions o;
  o.voxel_size_m = options.voxel_size_m;
  o.max_points = options.max_points;
  // Range gating happens per sensor in the decoder stage; the accumulator keeps everything it gets.
  o.min_range_m = 0.0;
  o.max_range_m = std::numeric_limits<double>::infinity();
  return o;
}
}  // namespace

MappingStage::MappingStage(const MappingOptions& options, BoundedQueue& input, ObjectPool<LidarSweep>& sweeps,
                           std::filesystem::path map_path)
    : input_(input), sweeps_(sweeps), map_path_(std::move(map_path)), accumulator_(accumulator_options(options)) {
  accumulator_.reserve(1 << 20);
}

bool MappingStage::poll_once(StageMetrics& metrics) {
  const auto handle = input_.pop();
  if (!handle) return false;
  const Time popped = monotonic_now();
  LidarSweep& sweep = sweeps_[*handle];
  metrics.handover_latency.record(popped - sweep.enqueue_time);
  // Base fixed at the map origin until odometry provides T_map_base (see header).
  const mapping::VoxelInsertCounts counts = accumulator_.insert(sweep.cloud, sweep.T_base_sensor);
  sweeps_count_.fetch_add(1, std::memory_order_relaxed);
  points_in_.fetch_add(sweep.cloud.size(), std::memory_order_relaxed);
  points_inserted_.fetch_add(counts.inserted, std::memory_order_relaxed);
  points_rejected_.fetch_add(counts.total() - counts.inserted, std::memory_order_relaxed);
  voxels_.store(accumulator_.size(), std::memory_order_relaxed);
  if (observer_ != nullptr) {
    last_frame_time_ = sweep.cloud.frame_time;
    observer_->on_sweep(sweep);
    if (observer_->map_wanted(popped)) observer_->on_map(accumulator_, last_frame_time_);
  }
  sweeps_.release(*handle);
  input_.complete();
  metrics.processed.fetch_add(1, std::memory_order_relaxed);
  metrics.processing_latency.record(monotonic_now() - popped);
  return true;
}

void MappingStage::finish() {
  memory_bytes_.store(accumulator_.stats().memory_bytes, std::memory_order_relaxed);
  if (observer_ != nullptr && accumulator_.size() > 0) observer_->on_map(accumulator_, last_frame_time_);  // final map
  if (map_path_.empty()) return;
  try {
    mapping::write_ply_binary(map_path_, accumulator_);
    map_written_.store(true);
    logger("mapping")->info("wrote {} ({} points)", map_path_.string(), accumulator_.size());
  } catch (const std::exception& e) {
    logger("mapping")->error("could not write the map: {}", e.what());
  }
}

MappingStats MappingStage::stats() const {
  return MappingStats{sweeps_count_.load(), points_in_.load(), points_inserted_.load(), points_rejected_.load(),
                      voxels_.load(), memory_bytes_.load()};
}

}  // namespace cairn::daemon
