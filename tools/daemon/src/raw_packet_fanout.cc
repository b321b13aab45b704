#include "cairn/daemon/raw_packet_fanout.h"

namespace cairn::daemon {

bool RawPacketFanout::publish(std::uint32_t handle, bool back_pressure, const std::atomic<bool>& stop) {
  if (consumers_.empty()) {
    pool_.publish(handle, 1);
    pool_.release(handle);
    return true;
  }
  pool_.slot(handle).enqueue_time = monotonic_now();
  pool_.publish(handle, static_cast<std::uint32_t>(consumers_.size()));
  bool all_delivered = true;
  for (BoundedQueue* queue : consumers_) {
    if (back_pressure || queue->policy() == QueueOverflowPolicy::kNeverDrop) {
      if (!queue->push_blocking(handle, stop)) {
        pool_.release(handle);  // this consumer will never see it
        all_delivered = false;
      }
      continue;
    }
    std::uint32_t evicted = BoundedQueue::kNil;
    if (queue->push(handle, evicted) == BoundedQueue::PushOutcome::kPushedEvictedOldest) {
      pool_.release(evicted);  // the evicted slot lost this consumer's reference
    }
  }
  return all_delivered;
}

}  // namespace cairn::daemon
