#include "cairn/daemon/actuator_angle_feed.h"

#include <algorithm>
#include <bit>

namespace cairn::daemon {

ActuatorAngleFeed::ActuatorAngleFeed(std::uint32_t capacity)
    : ring_(std::bit_ceil(std::max<std::uint64_t>(capacity, 2))), mask_(ring_.size() - 1) {}

bool ActuatorAngleFeed::push(const ActuatorEvent& event) {
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - head_.load(std::memory_order_acquire) >= ring_.size()) {
    overflows_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[tail & mask_] = event;
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

bool ActuatorAngleFeed::pop(ActuatorEvent& event) {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head == tail_.load(std::memory_order_acquire)) return false;
  event = ring_[head & mask_];
  head_.store(head + 1, std::memory_order_release);
  return true;
}

}  // namespace cairn::daemon
