#pragma once
// Builds the map from lidar sweeps. Until odometry exists (estimation issue) the robot base is taken
// as fixed at the map origin, so this is exact for a static sensor (the bundled demo, a parked robot)
// and a raw accumulation otherwise. Writes `map.ply` (binary PLY, one point per voxel) on finish().

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/daemon/cloud_observer.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

struct MappingStats {
  std::uint64_t sweeps = 0;
  std::uint64_t points_in = 0;
  std::uint64_t points_inserted = 0;
  std::uint64_t points_rejected = 0;
  std::uint64_t voxels = 0;
  std::uint64_t memory_bytes = 0;
};

class MappingStage : public Stage {
 public:
  // `map_path` empty: no file is written.
  MappingStage(const MappingOptions& options, BoundedQueue& input, ObjectPool<LidarSweep>& sweeps,
               std::filesystem::path map_path);

  bool poll_once(StageMetrics& metrics) override;
  void finish() override;

  MappingStats stats() const;  // any thread
  // Optional (the DDS outlet): told about every sweep and, when it wants it, the map. Set before start.
  void set_observer(CloudObserver* observer) { observer_ = observer; }
  const std::filesystem::path& map_path() const { return map_path_; }
  bool map_written() const { return map_written_.load(); }

 private:
  BoundedQueue& input_;
  ObjectPool<LidarSweep>& sweeps_;
  std::filesystem::path map_path_;
  mapping::VoxelPointCloudAccumulator accumulator_;
  std::atomic<std::uint64_t> sweeps_count_{0};
  std::atomic<std::uint64_t> points_in_{0};
  std::atomic<std::uint64_t> points_inserted_{0};
  std::atomic<std::uint64_t> points_rejected_{0};
  std::atomic<std::uint64_t> voxels_{0};
  std::atomic<std::uint64_t> memory_bytes_{0};
  std::atomic<bool> map_written_{false};
  CloudObserver* observer_ = nullptr;
  Time last_frame_time_;
};

}  // namespace cairn::daemon
