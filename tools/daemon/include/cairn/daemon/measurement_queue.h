#pragma once
// Hand-over of decoded measurements (IMU samples, track encoder samples, radar detections) from a
// decoder stage to their consumer: preallocated objects in an ObjectPool, handles in a BoundedQueue
// (the pipeline's, so health and lockstep drain see it). The producer copies the value into a free
// object; never-drop queues (or back-pressured replay) wait for room until `stop`, drop-oldest queues
// evict the oldest element and count it.
//
// A measurement travels with its best host-clock time: the device time mapped through the device's
// clock model when the device stamps its data, else the receive time.
//
// Thread-safety: one producer thread (publish) and one consumer thread (consume); counters any thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <thread>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/time.h"

namespace cairn::daemon {

template <typename T>
struct Stamped {
  T value;
  Time time;                       // host CLOCK_MONOTONIC time of the measurement
  bool from_device_clock = false;  // `time` is device time through the clock model (else receive time)
};

template <typename T>
class MeasurementQueue {
 public:
  // `queue` (not owned) carries the handles; objects are sized by `make` (reserve capacity there).
  MeasurementQueue(BoundedQueue& queue, const std::function<T()>& make = [] { return T{}; })
      : queue_(queue), pool_(queue.depth_limit() + 4, make) {}

  // Returns false when the value was lost (dropped for lack of an object, or `stop` while waiting).
  bool publish(const T& value, bool back_pressure, const std::atomic<bool>& stop) {
    const bool wait = back_pressure || queue_.policy() == QueueOverflowPolicy::kNeverDrop;
    std::optional<std::uint32_t> handle = pool_.acquire();
    while (!handle && wait && !stop.load(std::memory_order_relaxed)) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      handle = pool_.acquire();
    }
    if (!handle) {
      lost_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    pool_[*handle] = value;
    if (wait) {
      if (queue_.push_blocking(*handle, stop)) return true;
      pool_.release(*handle);
      lost_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    std::uint32_t evicted = BoundedQueue::kNil;
    if (queue_.push(*handle, evicted) == BoundedQueue::PushOutcome::kPushedEvictedOldest) pool_.release(evicted);
    return true;
  }

  // Consumer: pops one element, calls f(const T&), releases it and marks it complete. False when empty.
  template <typename F>
  bool consume(F&& f) {
    const auto handle = queue_.pop();
    if (!handle) return false;
    f(pool_[*handle]);
    pool_.release(*handle);
    queue_.complete();
    return true;
  }

  BoundedQueue& queue() { return queue_; }
  std::uint64_t lost() const { return lost_.load(std::memory_order_relaxed); }

 private:
  BoundedQueue& queue_;
  ObjectPool<T> pool_;
  std::atomic<std::uint64_t> lost_{0};
};

}  // namespace cairn::daemon
