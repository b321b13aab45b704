#pragma once
// A full lidar sweep handed from a lidar decoder stage to the mapping stage through an
// ObjectPool<LidarSweep> (preallocated clouds) and a BoundedQueue of handles.

#include <cstdint>

#include "cairn/core/point_cloud.h"
#include "cairn/core/transform.h"

namespace cairn::daemon {

struct LidarSweep {
  PointCloud cloud;          // sensor frame, per-point times
  std::uint32_t source_index = 0;
  Rigid3d T_base_sensor;     // static mount at frame_time (actuated mounts: see the drivers issue)
  std::uint64_t sequence = 0;
  Time enqueue_time;         // host CLOCK_MONOTONIC when handed to mapping (latency)
};

}  // namespace cairn::daemon
