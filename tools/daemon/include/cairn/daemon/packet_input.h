#pragma once
// The input side every raw-packet decoder stage shares: pop one packet handle, record the hand-over
// latency, let the stage process the slot, release the slot, mark the queue element complete (after
// the stage's downstream pushes, which lockstep replay relies on) and record the processing latency.

#include <cstdint>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/core/time.h"
#include "cairn/daemon/stage_metrics.h"

namespace cairn::daemon {

// Returns false when the queue was empty. `process` is called as process(const PacketSlot&).
template <typename Process>
bool consume_packet(BoundedQueue& input, PacketPool& pool, StageMetrics& metrics, Process&& process) {
  const auto handle = input.pop();
  if (!handle) return false;
  const Time popped = monotonic_now();
  const PacketSlot& slot = pool.slot(*handle);
  metrics.handover_latency.record(popped - slot.enqueue_time);
  process(slot);
  pool.release(*handle);
  input.complete();
  metrics.processed.fetch_add(1, std::memory_order_relaxed);
  metrics.processing_latency.record(monotonic_now() - popped);
  return true;
}

}  // namespace cairn::daemon
