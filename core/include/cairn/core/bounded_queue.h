#pragma once
// Bounded lock-free hand-over queue between two pipeline threads: a single-producer single-consumer
// ring of 32-bit handles (pool slot indices), so nothing is copied or allocated on the hot path.
//
// Each queue declares what happens when it is full:
//  - kNeverDrop (IMU, encoders): push() fails and raises the full alarm; the producer keeps the element
//    and retries (push_blocking) — nothing is lost, the queue is sized for seconds of data.
//  - kDropOldest (lidar packets): push() evicts the oldest queued element, hands it back to the producer
//    (to return its slot to the pool) and counts the drop. Fresh data beats stale data for a lidar.
// The producer evicts by taking the oldest element itself, so in drop-oldest queues both threads
// advance the read index (by compare-and-swap); never-drop queues advance it with a plain store.
// Every counter has a single writer and lives on its writer's cache line, so a hand-over costs no
// locked instruction on the producer side (the wake signal aside) and one CAS at most on the consumer.
//
// Thread-safety: one producer thread calls push*; one consumer thread calls pop/complete; any
// thread may read stats(). Depth is exact up to in-flight races of one element.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "cairn/core/time.h"
#include "cairn/core/wake_signal.h"

namespace cairn {

enum class QueueOverflowPolicy { kNeverDrop, kDropOldest };

const char* to_string(QueueOverflowPolicy policy);

struct QueueStats {
  std::uint64_t pushed = 0;       // accepted elements
  std::uint64_t completed = 0;    // elements the consumer finished (see complete())
  std::uint64_t dropped = 0;      // evicted by drop-oldest
  std::uint64_t full_events = 0;  // push attempts that found the queue full
  std::uint32_t depth = 0;        // elements queued now
  std::uint32_t high_water = 0;   // deepest seen
  std::uint32_t capacity = 0;
  bool full_alarm = false;        // a never-drop queue was full since the last clear_alarm()
};

class BoundedQueue {
 public:
  static constexpr std::uint32_t kNil = UINT32_MAX;  // reserved, never a valid handle

  // `depth` >= 1 is the logical capacity. `consumer_signal` (optional, not owned) is notified on push.
  BoundedQueue(std::string name, std::uint32_t depth, QueueOverflowPolicy policy, WakeSignal* consumer_signal = nullptr);

  enum class PushOutcome { kPushed, kPushedEvictedOldest, kFull };

  // Non-blocking push. On kPushedEvictedOldest, `evicted` receives the handle the producer now owns.
  PushOutcome push(std::uint32_t handle, std::uint32_t& evicted);

  // Back-pressure producer path (never-drop queues; any queue while replaying at maximum speed): waits
  // for room until accepted or `stop` becomes true (returns false then). Never evicts, whatever the policy.
  bool push_blocking(std::uint32_t handle, const std::atomic<bool>& stop);

  std::optional<std::uint32_t> pop();
  // Consumer marks a popped element as fully processed (after pushing anything derived from it
  // downstream). Lockstep replay uses pushed == completed over all queues as "drained".
  // Release order: whatever the consumer pushed downstream before is visible to a thread that sees
  // this completion (see completed_count()).
  void complete() { completed_.store(completed_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  QueueStats stats() const;
  void clear_alarm() { full_alarm_.store(false, std::memory_order_relaxed); }
  const std::string& name() const { return name_; }
  QueueOverflowPolicy policy() const { return policy_; }
  std::uint32_t depth_limit() const { return depth_limit_; }
  // Acquire loads. Lockstep drain reads every queue's completed_count() before any pushed_count():
  // a completion seen implies the downstream pushes made before it are seen too.
  std::uint64_t pushed_count() const { return pushed_.load(std::memory_order_acquire); }
  std::uint64_t completed_count() const {
    return completed_.load(std::memory_order_acquire) + dropped_.load(std::memory_order_acquire);
  }

 private:
  bool take_oldest(std::uint32_t& handle);  // CAS on the read index (drop-oldest eviction and pop)

  std::string name_;
  QueueOverflowPolicy policy_;
  std::uint32_t depth_limit_;
  std::uint64_t mask_;
  WakeSignal* consumer_signal_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> slots_;  // atomic: an evicting producer may race a reader
  // Producer's line: write index and producer-only counters.
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> dropped_{0};  // evicted elements, counted as completed
  std::atomic<std::uint64_t> full_events_{0};
  std::atomic<std::uint32_t> high_water_{0};
  std::atomic<bool> full_alarm_{false};
  // Consumer's line: read index (also advanced by an evicting producer) and completions.
  alignas(64) std::atomic<std::uint64_t> head_{0};
  std::atomic<std::uint64_t> completed_{0};
};

}  // namespace cairn
