#include "cairn/core/bounded_queue.h"

#include <thread>

namespace cairn {

const char* to_string(QueueOverflowPolicy policy) {
  return policy == QueueOverflowPolicy::kNeverDrop ? "never_drop" : "drop_oldest";
}

BoundedQueue::BoundedQueue(std::string name, std::uint32_t depth, QueueOverflowPolicy policy,
                           WakeSignal* consumer_signal)
    : name_(std::move(name)),
      policy_(policy),
      depth_limit_(depth == 0 ? 1 : depth),
      consumer_signal_(consumer_signal),
      ring_(depth_limit_) {}

BoundedQueue::PushOutcome BoundedQueue::push(std::uint32_t handle, std::uint32_t& evicted) {
  PushOutcome outcome = PushOutcome::kPushed;
  // size_ counts elements pushed and not yet popped; only this producer increments it, so a size below
  // the limit guarantees room in the ring (whose capacity is >= the limit).
  if (size_.load(std::memory_order_acquire) >= depth_limit_) {
    full_events_.fetch_add(1, std::memory_order_relaxed);
    if (policy_ == QueueOverflowPolicy::kNeverDrop) {
      full_alarm_.store(true, std::memory_order_relaxed);
      return PushOutcome::kFull;
    }
    std::uint32_t oldest = kNil;
    if (ring_.try_pop(oldest)) {
      size_.fetch_sub(1, std::memory_order_acq_rel);
      dropped_.fetch_add(1, std::memory_order_relaxed);
      // An evicted element is never processed; count it complete so lockstep drain stays exact.
      completed_.fetch_add(1, std::memory_order_seq_cst);
      evicted = oldest;
      outcome = PushOutcome::kPushedEvictedOldest;
    }
    // else the consumer emptied a place meanwhile.
  }
  pushed_.fetch_add(1, std::memory_order_seq_cst);
  const std::uint32_t new_size = size_.fetch_add(1, std::memory_order_acq_rel) + 1;
  ring_.push(handle);  // cannot spin: there is room (see above)
  std::uint32_t hw = high_water_.load(std::memory_order_relaxed);
  while (new_size > hw && !high_water_.compare_exchange_weak(hw, new_size, std::memory_order_relaxed)) {
  }
  if (consumer_signal_ != nullptr) consumer_signal_->notify();
  return outcome;
}

bool BoundedQueue::push_blocking(std::uint32_t handle, const std::atomic<bool>& stop) {
  std::uint32_t unused = kNil;
  int attempts = 0;
  while (push(handle, unused) == PushOutcome::kFull) {
    if (stop.load(std::memory_order_relaxed)) return false;
    // Back off: spin a little, then yield the CPU to the consumer.
    if (++attempts < 64) {
      atomic_queue::spin_loop_pause();
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  return true;
}

std::optional<std::uint32_t> BoundedQueue::pop() {
  std::uint32_t handle = kNil;
  if (!ring_.try_pop(handle)) return std::nullopt;
  size_.fetch_sub(1, std::memory_order_acq_rel);
  return handle;
}

QueueStats BoundedQueue::stats() const {
  QueueStats s;
  s.completed = completed_.load(std::memory_order_relaxed);
  s.pushed = pushed_.load(std::memory_order_relaxed);
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.full_events = full_events_.load(std::memory_order_relaxed);
  s.depth = size_.load(std::memory_order_relaxed);
  s.high_water = high_water_.load(std::memory_order_relaxed);
  s.capacity = depth_limit_;
  s.full_alarm = full_alarm_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace cairn
