#pragma once
// Lets a consumer thread sleep until a producer hands over work, without a mutex: a futex on a 32-bit
// counter. Producers call notify() after pushing; the consumer calls wait_for() only after finding all
// of its queues empty. notify() costs one atomic add, plus a FUTEX_WAKE syscall only while a consumer
// is actually asleep. A timeout bounds the sleep so the consumer can beat its heartbeat and see stop.

#include <atomic>
#include <cstdint>

#include "cairn/core/time.h"

namespace cairn {

class WakeSignal {
 public:
  // Snapshot to pass to wait_for(): take it BEFORE checking the queues, so a push that races with the
  // check changes the counter and the wait returns at once.
  std::uint32_t epoch() const { return counter_.load(std::memory_order_acquire); }

  void notify();

  // Sleeps while the counter still equals `seen_epoch`, at most `timeout`. Spurious wake-ups are allowed.
  void wait_for(std::uint32_t seen_epoch, Duration timeout);

 private:
  std::atomic<std::uint32_t> counter_{0};
  std::atomic<std::uint32_t> sleepers_{0};
};

}  // namespace cairn
