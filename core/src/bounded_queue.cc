#include "cairn/core/bounded_queue.h"

#include <bit>
#include <chrono>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace cairn {
namespace {
void spin_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Single-writer counter increment: no locked instruction, release so readers see what preceded it.
void bump(std::atomic<std::uint64_t>& counter) {
  counter.store(counter.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}
}  // namespace

const char* to_string(QueueOverflowPolicy policy) {
  return policy == QueueOverflowPolicy::kNeverDrop ? "never_drop" : "drop_oldest";
}

BoundedQueue::BoundedQueue(std::string name, std::uint32_t depth, QueueOverflowPolicy policy,
                           WakeSignal* consumer_signal)
    : name_(std::move(name)),
      policy_(policy),
      depth_limit_(depth == 0 ? 1 : depth),
      mask_(std::bit_ceil(static_cast<std::uint64_t>(depth_limit_)) - 1),
      consumer_signal_(consumer_signal),
      slots_(std::make_unique<std::atomic<std::uint32_t>[]>(mask_ + 1)) {}

bool BoundedQueue::take_oldest(std::uint32_t& handle) {
  std::uint64_t head = head_.load(std::memory_order_relaxed);
  while (true) {
    if (head == tail_.load(std::memory_order_acquire)) return false;
    const std::uint32_t value = slots_[head & mask_].load(std::memory_order_relaxed);
    // Success means nobody else took `head`, so `value` is the element written there.
    if (head_.compare_exchange_weak(head, head + 1, std::memory_order_acq_rel, std::memory_order_relaxed)) {
      handle = value;
      return true;
    }
  }
}

BoundedQueue::PushOutcome BoundedQueue::push(std::uint32_t handle, std::uint32_t& evicted) {
  PushOutcome outcome = PushOutcome::kPushed;
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  // The read index only grows, so a stale value overestimates the depth: the check is conservative.
  if (tail - head_.load(std::memory_order_acquire) >= depth_limit_) {
    full_events_.store(full_events_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (policy_ == QueueOverflowPolicy::kNeverDrop) {
      full_alarm_.store(true, std::memory_order_relaxed);
      return PushOutcome::kFull;
    }
    std::uint32_t oldest = kNil;
    if (take_oldest(oldest)) {
      bump(dropped_);  // an evicted element is never processed: it counts as completed
      evicted = oldest;
      outcome = PushOutcome::kPushedEvictedOldest;
    }
    // else the consumer emptied a place meanwhile.
  }
  slots_[tail & mask_].store(handle, std::memory_order_relaxed);
  bump(pushed_);  // before the element becomes visible, so pushed >= completed at every instant
  tail_.store(tail + 1, std::memory_order_release);
  const std::uint64_t depth = tail + 1 - head_.load(std::memory_order_relaxed);
  if (depth > high_water_.load(std::memory_order_relaxed)) {
    high_water_.store(static_cast<std::uint32_t>(depth), std::memory_order_relaxed);
  }
  if (consumer_signal_ != nullptr) consumer_signal_->notify();
  return outcome;
}

bool BoundedQueue::push_blocking(std::uint32_t handle, const std::atomic<bool>& stop) {
  std::uint32_t unused = kNil;
  int attempts = 0;
  bool counted = false;
  while (true) {
    // Back pressure waits for room whatever the policy: a drop-oldest queue must not evict here.
    const bool full = tail_.load(std::memory_order_relaxed) - head_.load(std::memory_order_acquire) >= depth_limit_;
    if (!full || policy_ == QueueOverflowPolicy::kNeverDrop) {
      if (push(handle, unused) != PushOutcome::kFull) return true;  // never-drop: push() raised the alarm
    } else if (!counted) {
      full_events_.store(full_events_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      counted = true;
    }
    if (stop.load(std::memory_order_relaxed)) return false;
    // Back off: spin a little, then yield the CPU to the consumer.
    if (++attempts < 64) {
      spin_pause();
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
}

std::optional<std::uint32_t> BoundedQueue::pop() {
  if (policy_ == QueueOverflowPolicy::kDropOldest) {
    std::uint32_t handle = kNil;
    if (!take_oldest(handle)) return std::nullopt;
    return handle;
  }
  // Never-drop: the consumer is the only reader, a plain store advances the read index.
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head == tail_.load(std::memory_order_acquire)) return std::nullopt;
  const std::uint32_t handle = slots_[head & mask_].load(std::memory_order_relaxed);
  head_.store(head + 1, std::memory_order_release);
  return handle;
}

QueueStats BoundedQueue::stats() const {
  QueueStats s;
  s.completed = completed_count();
  s.pushed = pushed_.load(std::memory_order_relaxed);
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.full_events = full_events_.load(std::memory_order_relaxed);
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  s.depth = tail > head ? static_cast<std::uint32_t>(tail - head) : 0;
  s.high_water = high_water_.load(std::memory_order_relaxed);
  s.capacity = depth_limit_;
  s.full_alarm = full_alarm_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace cairn
