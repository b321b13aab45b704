#pragma once
// What the mapping stage tells an observer (the DDS outlet) about the clouds it handles. Called on the
// mapping thread; implementations must not block (copy into a mailbox and return).

#include "cairn/core/time.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

class CloudObserver {
 public:
  virtual ~CloudObserver() = default;
  // After `sweep` was inserted into the map.
  virtual void on_sweep(const LidarSweep& sweep) = 0;
  // Cheap: whether on_map() should be called now (throttling); `now` is CLOCK_MONOTONIC.
  virtual bool map_wanted(Time now) = 0;
  // The accumulated map (map frame); `stamp` is the newest sweep's frame time.
  virtual void on_map(const mapping::VoxelPointCloudAccumulator& map, Time stamp) = 0;
};

}  // namespace cairn::daemon
