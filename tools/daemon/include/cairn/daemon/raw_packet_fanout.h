#pragma once
// Producer side of one device source: hands a filled packet slot to every consumer queue of that
// source (recorder, decoder stage), applying each queue's overflow policy. With `back_pressure` (replay
// faster than real time) every queue is treated as never-drop, since a recording cannot overrun.
// Thread-safety: used only by the source's own thread.

#include <atomic>
#include <cstdint>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"

namespace cairn::daemon {

class RawPacketFanout {
 public:
  explicit RawPacketFanout(PacketPool& pool) : pool_(pool) {}

  void add_consumer(BoundedQueue& queue) { consumers_.push_back(&queue); }
  std::size_t consumer_count() const { return consumers_.size(); }
  PacketPool& pool() { return pool_; }

  // Publishes `handle` (owned by the caller until now). Returns false only if a never-drop hand-over
  // was abandoned because `stop` was raised.
  bool publish(std::uint32_t handle, bool back_pressure, const std::atomic<bool>& stop);

 private:
  PacketPool& pool_;
  std::vector<BoundedQueue*> consumers_;
};

}  // namespace cairn::daemon
