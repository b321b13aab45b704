#include "cairn/daemon/sweep_output.h"

namespace cairn::daemon {

LidarSweep* SweepOutput::begin() {
  const auto handle = sweeps_.acquire();
  if (!handle) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  handle_ = *handle;
  LidarSweep& sweep = sweeps_[handle_];
  sweep.cloud.clear();
  return &sweep;
}

void SweepOutput::commit(const Rigid3d& T_base_sensor) {
  const std::uint32_t handle = handle_;
  handle_ = ObjectPool<LidarSweep>::kNil;
  LidarSweep& sweep = sweeps_[handle];
  sweep.source_index = source_index_;
  sweep.T_base_sensor = T_base_sensor;
  sweep.sequence = sweeps_count_.load(std::memory_order_relaxed);
  sweeps_count_.fetch_add(1, std::memory_order_relaxed);
  sweep.enqueue_time = monotonic_now();
  if (back_pressure_ || output_.policy() == QueueOverflowPolicy::kNeverDrop) {
    if (!output_.push_blocking(handle, stop_)) sweeps_.release(handle);
    return;
  }
  std::uint32_t evicted = BoundedQueue::kNil;
  if (output_.push(handle, evicted) == BoundedQueue::PushOutcome::kPushedEvictedOldest) {
    sweeps_.release(evicted);
    dropped_.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace cairn::daemon
