#pragma once
// Builds the map from lidar sweeps. Writes `map.ply` (binary PLY, one point per voxel) on finish().
//
// Without odometry (the profile has none, or it has not started yet: no IMU data so far) the robot base
// is taken as fixed at the map origin, which is exact for a static sensor (the bundled demo, a parked
// robot) and a raw accumulation otherwise.
//
// With odometry (sweep_odometry.h), the odometry lidar's sweeps are handed to it in the base frame and,
// once registered, inserted motion-compensated at their lidar-inertial pose; the observer gets the
// compensated sweep (base frame at the sweep end) and the pose. Other lidars' sweeps are then only
// published, not mapped. The stage also runs when the measurement thread signals that the IMU now
// covers a queued sweep (SweepOdometry::needs_registration_at), so registration does not wait for the
// next sweep (in lockstep replay the measurement thread then waits for that registration, see
// SweepOdometry::wait_until_registered_through, so the result depends only on the input order).
//
// With loop closure (MappingOdometry::loop_closure), every registered sweep also goes to a
// GlobalSlam3d on this thread (its searches and solves run on their own threads; lockstep when the
// daemon replays in lockstep). The observer then gets poses, the map -> odom correction and the live
// map in its optimised world frame (live_world_map.h): each sweep is inserted at
// T_world_local * T_local_base (sweeps mapped at the origin before the odometry started: at
// T_world_local, live map only), and once the GlobalSlam3d has applied a new optimisation (its
// statistics' optimisation count changed) the live map is re-assembled from chunks of sweeps at the
// current optimised sweep poses (slam_->trajectory()) — with an observer only (nobody else sees the
// live map before finish()), on a worker thread, one at a time (a newer optimisation waits for it) and
// at most every live_map_period_s. The mapping thread swaps the finished map in at a later sweep or
// idle call, and offers it (map_wanted()) then; until then the observer gets the previous map with the
// newer sweeps at the new correction. map.ply (and the final on_map) is assembled at finish() from the
// chunks placed by the final optimised poses, and trajectory_optimized.tum (beside trajectory.tum)
// holds the optimised pose of every sweep.
//
// State (MappingOdometry::load_state / save_state): the GlobalSlam3d is loaded in the constructor
// (start-up; a missing or corrupt file throws std::runtime_error naming it) with the options' mode:
// kMapping continues the loaded graph in the same odometry frame — sweeps stamped at or before its last
// loaded sweep are taken as already in it (a replay of a recording whose start was saved) and not given
// again — kLocalization localises this run's sweeps in the frozen map, seeded by
// initial_T_world_local (poses, map -> odom, trajectory_optimized.tum and map.ply are then this run's,
// in the map's frame). save_state is written at finish(), after the final optimisation; a failed save
// is logged and counted (state_files()), never thrown, and the other outputs are still written.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/daemon/cloud_observer.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/daemon/live_world_map.h"
#include "cairn/daemon/loop_closure_summary.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

struct MappingStats {
  std::uint64_t sweeps = 0;
  std::uint64_t points_in = 0;
  std::uint64_t points_inserted = 0;
  std::uint64_t points_rejected = 0;
  std::uint64_t voxels = 0;
  std::uint64_t memory_bytes = 0;
  std::uint64_t sweeps_at_origin = 0;      // mapped with the base at the origin (no odometry yet)
  std::uint64_t sweeps_registered = 0;     // mapped at their lidar-inertial pose
  std::uint64_t sweeps_not_mapped = 0;     // other lidars' sweeps while odometry runs
  // With loop closure and an observer: live-map re-assemblies after optimisations (LiveWorldMapStats).
  std::uint64_t live_map_reassemblies = 0;
  double live_map_reassembly_max_s = 0.0;
  double live_map_reassembly_total_s = 0.0;
};

// What the stage does with odometry; absent: none.
struct MappingOdometry {
  SweepOdometry* odometry = nullptr;        // not owned
  std::uint32_t lidar_source_index = 0;     // LidarSweep::source_index of the odometry lidar
  Eigen::Vector3d sensor_origin_in_base = Eigen::Vector3d::Zero();  // the lidar's origin (static part)
  std::filesystem::path trajectory_path;    // empty: none; else one TUM line per registered sweep
  std::optional<mapping::GlobalSlam3dOptions> loop_closure;  // nullopt: odometry only
  std::filesystem::path load_state;         // with loop_closure: the back-end is loaded from it; empty: new
  std::filesystem::path save_state;         // with loop_closure: written at finish(); empty: none
  // With loop_closure and an observer: live-map re-assemblies start at most this often (each costs a
  // worker seconds of CPU on a large map); 0: after every optimisation, one at a time.
  double live_map_period_s = 0.0;
};

class MappingStage : public Stage {
 public:
  // `map_path` empty: no file is written. Throws std::runtime_error when the trajectory file cannot be
  // created or the load_state file cannot be loaded (the message names it).
  MappingStage(const MappingOptions& options, BoundedQueue& input, ObjectPool<LidarSweep>& sweeps,
               std::filesystem::path map_path, std::optional<MappingOdometry> odometry = std::nullopt);

  bool poll_once(StageMetrics& metrics) override;
  void on_idle(Time now) override;  // swaps in a finished live-map re-assembly
  void finish() override;

  MappingStats stats() const;  // any thread
  // Optional (the DDS outlet): told about every sweep and, when it wants it, the map. Set before start.
  void set_observer(CloudObserver* observer);
  const std::filesystem::path& map_path() const { return map_path_; }
  bool map_written() const { return map_written_.load(); }
  // With loop closure, after finish() (the stage's thread has stopped): its statistics.
  std::optional<mapping::GlobalSlam3dStatistics> loop_closure_stats() const { return loop_closure_stats_; }
  // With loop closure, after finish(): the state files loaded and saved.
  const GlobalSlam3dStateFiles& state_files() const { return state_files_; }

 private:
  void map_at_origin(const LidarSweep& sweep, Time now);
  void map_registered(const RegisteredSweep& r, Time now);
  void offer_map(Time now);
  const mapping::VoxelPointCloudAccumulator& map() const { return live_map_ ? live_map_->map() : accumulator_; }
  void make_live_map();
  bool follow_optimizations(Time now);
  void finish_loop_closure();
  void save_state();

  BoundedQueue& input_;
  ObjectPool<LidarSweep>& sweeps_;
  std::filesystem::path map_path_;
  std::optional<MappingOdometry> odometry_;
  std::ofstream trajectory_;
  mapping::VoxelPointCloudAccumulator accumulator_;  // the map without loop closure (or without live_map_)
  std::atomic<std::uint64_t> sweeps_count_{0};
  std::atomic<std::uint64_t> points_in_{0};
  std::atomic<std::uint64_t> points_inserted_{0};
  std::atomic<std::uint64_t> points_rejected_{0};
  std::atomic<std::uint64_t> voxels_{0};
  std::atomic<std::uint64_t> memory_bytes_{0};
  std::atomic<std::uint64_t> sweeps_at_origin_{0};
  std::atomic<std::uint64_t> sweeps_registered_{0};
  std::atomic<std::uint64_t> sweeps_not_mapped_{0};
  std::atomic<bool> map_written_{false};
  CloudObserver* observer_ = nullptr;
  Time last_frame_time_;
  std::unique_ptr<mapping::GlobalSlam3d> slam_;
  mapping::VoxelAccumulatorOptions voxel_options_;
  // With loop closure and map.ply or an observer: the chunks the pose graph can move and the live map.
  std::unique_ptr<LiveWorldMap> live_map_;
  std::size_t live_map_optimizations_ = 0;  // slam_'s optimisation count the live map was rebuilt for
  std::optional<Time> live_map_requested_;  // when the last re-assembly started (monotonic)
  std::atomic<std::uint64_t> live_map_reassemblies_{0};
  std::atomic<double> live_map_reassembly_max_s_{0.0};
  std::atomic<double> live_map_reassembly_total_s_{0.0};
  std::optional<mapping::GlobalSlam3dStatistics> loop_closure_stats_;
  GlobalSlam3dStateFiles state_files_;
  std::vector<Time> loaded_stamps_;      // continued mapping: the loaded sweeps' stamps (trajectory indices 0..)
  std::size_t sweeps_given_ = 0;         // to slam_ this run; trajectory index = trajectory_offset_ + count
  std::size_t trajectory_offset_ = 0;    // loaded sweeps in slam_->trajectory() (continued mapping; else 0)
};

}  // namespace cairn::daemon
