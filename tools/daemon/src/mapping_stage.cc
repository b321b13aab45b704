#include "cairn/daemon/mapping_stage.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "cairn/core/logging.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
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

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

MappingStage::MappingStage(const MappingOptions& options, BoundedQueue& input, ObjectPool<LidarSweep>& sweeps,
                           std::filesystem::path map_path, std::optional<MappingOdometry> odometry)
    : input_(input),
      sweeps_(sweeps),
      map_path_(std::move(map_path)),
      odometry_(std::move(odometry)),
      accumulator_(accumulator_options(options)),
      voxel_options_(accumulator_options(options)) {
  if (odometry_ && odometry_->loop_closure) {
    if (odometry_->load_state.empty()) {
      slam_ = std::make_unique<mapping::GlobalSlam3d>(*odometry_->loop_closure);
    } else {
      const auto load_start = std::chrono::steady_clock::now();
      Result<std::unique_ptr<mapping::GlobalSlam3d>> loaded =
          mapping::GlobalSlam3d::load(odometry_->load_state, *odometry_->loop_closure);
      if (!loaded) throw std::runtime_error("loop_closure.load_state: " + loaded.error().message);
      slam_ = std::move(*loaded);
      state_files_.loaded = odometry_->load_state;
      state_files_.localized = odometry_->loop_closure->mode == mapping::GlobalSlam3dMode::kLocalization;
      state_files_.load_s = seconds_since(load_start);
      if (!state_files_.localized) loaded_stamps_ = slam_->trajectory_stamps();
      trajectory_offset_ = loaded_stamps_.size();
      const mapping::GlobalSlam3dStatistics s = slam_->statistics();
      logger("mapping")->info("loaded {} ({} sweeps, {} submaps) in {:.3f} s; {}", odometry_->load_state.string(),
                              s.loaded_sweeps, s.submaps, state_files_.load_s,
                              state_files_.localized ? "localising in it" : "continuing after its last sweep");
    }
    state_files_.saved = odometry_->save_state;
    live_map_optimizations_ = slam_->statistics().optimizations;  // a loaded state's count
    if (!map_path_.empty()) make_live_map();
  } else {
    accumulator_.reserve(1 << 20);
  }
  if (odometry_ && !odometry_->trajectory_path.empty()) {
    trajectory_.open(odometry_->trajectory_path, std::ios::out | std::ios::trunc);
    if (!trajectory_) throw std::runtime_error("cannot write the trajectory " + odometry_->trajectory_path.string());
  }
}

void MappingStage::make_live_map() {
  LiveWorldMapOptions o;
  o.chunks.voxels = voxel_options_;
  o.initial_reserve_voxels = 1 << 20;
  live_map_ = std::make_unique<LiveWorldMap>(o);
}

void MappingStage::set_observer(CloudObserver* observer) {
  observer_ = observer;
  if (observer_ != nullptr && slam_ && !live_map_) make_live_map();
}

bool MappingStage::poll_once(StageMetrics& metrics) {
  const auto handle = input_.pop();
  const Time popped = monotonic_now();
  const auto on_registered = [this, popped](const RegisteredSweep& r) { map_registered(r, popped); };
  if (!handle) {
    // Woken by the measurement thread: the IMU now covers a queued sweep.
    if (!odometry_ || odometry_->odometry->pending() == 0) return false;
    const std::size_t registered = odometry_->odometry->register_ready(false, on_registered);
    if (registered > 0) metrics.processing_latency.record(monotonic_now() - popped);
    return registered > 0;
  }
  LidarSweep& sweep = sweeps_[*handle];
  metrics.handover_latency.record(popped - sweep.enqueue_time);
  sweeps_count_.fetch_add(1, std::memory_order_relaxed);
  points_in_.fetch_add(sweep.cloud.size(), std::memory_order_relaxed);
  if (!odometry_) {
    map_at_origin(sweep, popped);
  } else if (sweep.source_index != odometry_->lidar_source_index) {
    sweeps_not_mapped_.fetch_add(1, std::memory_order_relaxed);
    if (observer_ != nullptr) observer_->on_sweep(sweep.cloud);
  } else if (!odometry_->odometry->latest()) {
    map_at_origin(sweep, popped);  // the odometry has not started (no IMU data yet)
  } else {
    odometry_->odometry->queue_sweep(sweep.cloud, sweep.T_base_sensor, odometry_->sensor_origin_in_base);
  }
  sweeps_.release(*handle);
  // Before completing: a lockstep drain then includes the registration.
  if (odometry_) odometry_->odometry->register_ready(false, on_registered);
  input_.complete();
  metrics.processed.fetch_add(1, std::memory_order_relaxed);
  metrics.processing_latency.record(monotonic_now() - popped);
  return true;
}

void MappingStage::map_at_origin(const LidarSweep& sweep, Time now) {
  // With loop closure: the base at the odometry frame's origin, in the live map only (no pose-graph node).
  const mapping::VoxelInsertCounts counts =
      live_map_ ? live_map_->insert(std::nullopt, sweep.cloud, sweep.T_base_sensor, slam_->T_world_local())
                : accumulator_.insert(sweep.cloud, sweep.T_base_sensor);
  sweeps_at_origin_.fetch_add(1, std::memory_order_relaxed);
  points_inserted_.fetch_add(counts.inserted, std::memory_order_relaxed);
  points_rejected_.fetch_add(counts.total() - counts.inserted, std::memory_order_relaxed);
  voxels_.store(map().size(), std::memory_order_relaxed);
  last_frame_time_ = sweep.cloud.frame_time;
  if (observer_ != nullptr) observer_->on_sweep(sweep.cloud);
  offer_map(now);
}

void MappingStage::map_registered(const RegisteredSweep& r, Time now) {
  last_frame_time_ = r.result.time;
  if (trajectory_.is_open()) {
    trajectory_ << mapping::format_tum_trajectory({{r.result.time, r.result.T_local_base}});
    trajectory_.flush();  // a killed daemon keeps every pose written so far
  }
  Rigid3d T_world_local;
  std::optional<std::size_t> chunk_index;  // the sweep's index in slam_->trajectory(); nullopt: none
  if (slam_) {
    // Continued mapping: a sweep up to the last loaded one is already in the graph (placed by its stamp).
    if (!loaded_stamps_.empty() && r.result.time <= loaded_stamps_.back()) {
      ++state_files_.skipped_sweeps;
      const auto loaded = std::lower_bound(loaded_stamps_.begin(), loaded_stamps_.end(), r.result.time);
      if (loaded != loaded_stamps_.end() && *loaded == r.result.time) {
        chunk_index = static_cast<std::size_t>(loaded - loaded_stamps_.begin());
      }
    } else {
      slam_->add_sweep(r.result.time, r.result.T_local_base, r.compensated.positions(), r.result.inserted_into);
      chunk_index = trajectory_offset_ + sweeps_given_;
      ++sweeps_given_;
    }
    T_world_local = slam_->T_world_local();
  }
  // In the world frame of the poses published below (identity without loop closure).
  const mapping::VoxelInsertCounts counts =
      live_map_ ? live_map_->insert(chunk_index, r.compensated, r.result.T_local_base, T_world_local)
                : accumulator_.insert(r.compensated, T_world_local * r.result.T_local_base);
  sweeps_registered_.fetch_add(1, std::memory_order_relaxed);
  points_inserted_.fetch_add(counts.inserted, std::memory_order_relaxed);
  points_rejected_.fetch_add(counts.total() - counts.inserted, std::memory_order_relaxed);
  if (slam_) follow_optimizations(now);
  voxels_.store(map().size(), std::memory_order_relaxed);
  if (observer_ != nullptr) {
    observer_->on_sweep(r.compensated);
    std::optional<Rigid3d> T_world_odom;
    if (r.T_local_odom) T_world_odom = T_world_local * *r.T_local_odom;
    observer_->on_lidar_pose(r.result.time, T_world_local * r.result.T_local_base, T_world_odom);
  }
  offer_map(now);
}

// After an optimisation the live map is rebuilt at the optimised poses (with an observer: nobody else
// reads it before finish()); one rebuild at a time, so a newer optimisation waits for the running one.
// Returns whether a finished rebuild was swapped in.
bool MappingStage::follow_optimizations(Time now) {
  if (!live_map_ || observer_ == nullptr) return false;
  const bool swapped = live_map_->poll();
  const LiveWorldMapStats& s = live_map_->stats();
  if (swapped) {
    logger("mapping")->debug("live map re-assembled from {} chunks: {} voxels, {:.3f} s on the worker, {:.1f} ms swap",
                             s.last_reassembly_chunks, live_map_->map().size(), s.last_reassembly_s, 1e3 * s.last_swap_s);
  }
  live_map_reassemblies_.store(s.reassemblies, std::memory_order_relaxed);
  live_map_reassembly_max_s_.store(s.max_reassembly_s, std::memory_order_relaxed);
  live_map_reassembly_total_s_.store(s.total_reassembly_s, std::memory_order_relaxed);
  if (live_map_->reassembling()) return swapped;
  if (live_map_requested_ && (now - *live_map_requested_).to_seconds() < odometry_->live_map_period_s) return swapped;
  const std::size_t optimizations = slam_->statistics().optimizations;
  if (optimizations != live_map_optimizations_ && live_map_->request_reassembly(slam_->trajectory())) {
    live_map_optimizations_ = optimizations;
    live_map_requested_ = now;
  }
  return swapped;
}

void MappingStage::on_idle(Time now) {
  if (!live_map_ || !live_map_->reassembling()) return;
  if (follow_optimizations(now)) {
    voxels_.store(map().size(), std::memory_order_relaxed);
    offer_map(now);
  }
}

void MappingStage::offer_map(Time now) {
  if (observer_ != nullptr && observer_->map_wanted(now)) observer_->on_map(map(), last_frame_time_);
}

void MappingStage::finish() {
  if (odometry_) {
    odometry_->odometry->register_ready(true, [this](const RegisteredSweep& r) { map_registered(r, monotonic_now()); });
  }
  if (slam_) finish_loop_closure();
  memory_bytes_.store(map().stats().memory_bytes, std::memory_order_relaxed);
  if (observer_ != nullptr && map().size() > 0) observer_->on_map(map(), last_frame_time_);  // final map
  if (map_path_.empty()) return;
  try {
    mapping::write_ply_binary(map_path_, map());
    map_written_.store(true);
    logger("mapping")->info("wrote {} ({} points)", map_path_.string(), map().size());
  } catch (const std::exception& e) {
    logger("mapping")->error("could not write the map: {}", e.what());
  }
}

// The final optimisation; then the optimised trajectory and the map re-assembled at the optimised poses.
void MappingStage::finish_loop_closure() {
  const std::vector<Rigid3d> world = slam_->finish();
  loop_closure_stats_ = slam_->statistics();
  if (!odometry_->save_state.empty()) save_state();
  const std::vector<Time> stamps = slam_->trajectory_stamps();
  if (!odometry_->trajectory_path.empty() && stamps.size() == world.size()) {
    mapping::Trajectory3d optimized;
    optimized.reserve(world.size());
    for (std::size_t k = 0; k < world.size(); ++k) optimized.push_back({stamps[k], world[k]});
    const std::filesystem::path path = odometry_->trajectory_path.parent_path() / "trajectory_optimized.tum";
    if (Result<void> w = mapping::write_tum_trajectory_file(path.string(), optimized); !w) {
      logger("mapping")->error("could not write {}: {}", path.string(), w.error().message);
    }
  }
  if (live_map_) {
    const LiveWorldMapStats& live = live_map_->stats();
    if (live.reassemblies > 0) {
      logger("mapping")->info(
          "live map: {} re-assemblies after optimisations, {:.3f} s at most, {:.3f} s in all; on this thread "
          "{:.1f} ms at most to start one, {:.1f} ms to swap one in",
          live.reassemblies, live.max_reassembly_s, live.total_reassembly_s, 1e3 * live.max_request_s,
          1e3 * live.max_swap_s);
    }
    live_map_->finish(world);
    voxels_.store(live_map_->map().size(), std::memory_order_relaxed);
  }
  logger("mapping")->info("loop closure: {} searches, {} accepted, {} optimisations", loop_closure_stats_->searches,
                          loop_closure_stats_->accepted, loop_closure_stats_->optimizations);
}

// Never throws: a map that cannot be saved must not cost the run's other outputs.
void MappingStage::save_state() {
  const std::filesystem::path& path = odometry_->save_state;
  const auto save_start = std::chrono::steady_clock::now();
  Result<void> saved = Error{"not saved"};
  try {
    saved = slam_->save(path);
  } catch (const std::exception& e) {
    saved = Error{path.string() + ": " + e.what()};
  }
  state_files_.save_s = seconds_since(save_start);
  if (!saved) {
    state_files_.save_errors = 1;
    state_files_.save_error = saved.error().message;
    logger("mapping")->error("could not save the 3D SLAM state: {}", saved.error().message);
    return;
  }
  std::error_code ec;
  state_files_.saved_bytes = std::filesystem::file_size(path, ec);
  logger("mapping")->info("saved the 3D SLAM state {} ({:.2f} MB) in {:.3f} s", path.string(),
                          static_cast<double>(state_files_.saved_bytes) / 1e6, state_files_.save_s);
}

MappingStats MappingStage::stats() const {
  MappingStats s;
  s.sweeps = sweeps_count_.load();
  s.points_in = points_in_.load();
  s.points_inserted = points_inserted_.load();
  s.points_rejected = points_rejected_.load();
  s.voxels = voxels_.load();
  s.memory_bytes = memory_bytes_.load();
  s.sweeps_at_origin = sweeps_at_origin_.load();
  s.sweeps_registered = sweeps_registered_.load();
  s.sweeps_not_mapped = sweeps_not_mapped_.load();
  s.live_map_reassemblies = live_map_reassemblies_.load();
  s.live_map_reassembly_max_s = live_map_reassembly_max_s_.load();
  s.live_map_reassembly_total_s = live_map_reassembly_total_s_.load();
  return s;
}

}  // namespace cairn::daemon
