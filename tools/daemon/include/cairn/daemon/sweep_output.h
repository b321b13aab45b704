#pragma once
// The output side of a lidar decoder stage: fills a preallocated LidarSweep from the ObjectPool and
// hands it to mapping. With back pressure (replay at max speed / lockstep) or a never-drop queue the
// push waits; otherwise the oldest queued sweep is evicted and counted. No free buffer: counted, dropped.
// Used by one stage thread.

#include <atomic>
#include <cstdint>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/transform.h"
#include "cairn/daemon/lidar_sweep.h"

namespace cairn::daemon {

class SweepOutput {
 public:
  SweepOutput(ObjectPool<LidarSweep>& sweeps, BoundedQueue& output, bool back_pressure, const std::atomic<bool>& stop,
              std::uint32_t source_index)
      : sweeps_(sweeps), output_(output), back_pressure_(back_pressure), stop_(stop), source_index_(source_index) {}

  // A cleared sweep buffer to fill, or nullptr (counted as dropped) when none is free. Call commit()
  // after filling a non-null buffer, before the next begin().
  LidarSweep* begin();
  void commit(const Rigid3d& T_base_sensor);

  std::uint64_t sweeps() const { return sweeps_count_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  ObjectPool<LidarSweep>& sweeps_;
  BoundedQueue& output_;
  bool back_pressure_;
  const std::atomic<bool>& stop_;
  std::uint32_t source_index_;
  std::uint32_t handle_ = ObjectPool<LidarSweep>::kNil;
  std::atomic<std::uint64_t> sweeps_count_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace cairn::daemon
