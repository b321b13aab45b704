#pragma once
// What the mapping stage tells an observer (the DDS outlet) about the clouds it handles. Called on the
// mapping thread; implementations must not block (copy into a mailbox and return).

#include <optional>

#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/core/point_cloud.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

class CloudObserver {
 public:
  virtual ~CloudObserver() = default;
  // After a sweep was handled: the sweep as decoded (frame_id = the sensor frame), or, with odometry,
  // motion-compensated (frame_id = the base frame, at the sweep end).
  virtual void on_sweep(const PointCloud& sweep) = 0;
  // Cheap: whether on_map() should be called now (throttling); `now` is CLOCK_MONOTONIC.
  virtual bool map_wanted(Time now) = 0;
  // The accumulated map (map frame); `stamp` is the newest sweep's frame time.
  virtual void on_map(const mapping::VoxelPointCloudAccumulator& map, Time stamp) = 0;
  // With odometry, after each sweep the lidar-inertial odometry registered: the base pose in the map
  // frame at the sweep end and the map -> odom correction (nullopt before the wheel-inertial odometry
  // had a pose at `stamp`).
  virtual void on_lidar_pose(Time stamp, const Rigid3d& T_map_base, const std::optional<Rigid3d>& T_map_odom) = 0;
};

}  // namespace cairn::daemon
