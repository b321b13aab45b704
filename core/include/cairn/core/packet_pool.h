#pragma once
// Preallocated raw-packet slots shared by one source thread (the writer) and the stages that read its
// packets (recorder, decoder). A slot is filled once, handed to N consumers by handle through
// BoundedQueues, and returns to the free list when the last consumer releases it — so the hot path
// never allocates and no byte is copied after the socket read.
//
// Thread-safety: acquire() from the producing thread; release() and view() from any consumer thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <atomic_queue/atomic_queue.h>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn {

struct PacketSlot {
  std::uint16_t stream_id = 0;
  StreamKind kind = StreamKind::kUdp;
  Time receive_time;          // host receive time (live) or recorded log time (replay)
  Time enqueue_time;          // host CLOCK_MONOTONIC when handed to the consumers (latency)
  std::uint32_t size = 0;     // bytes used
  std::uint64_t sequence = 0; // per-pool running number, for gap detection downstream
  std::byte* data = nullptr;  // capacity() bytes, owned by the pool
};

class PacketPool {
 public:
  static constexpr std::uint32_t kNil = UINT32_MAX;

  PacketPool(std::string name, std::uint32_t slot_count, std::uint32_t slot_capacity_bytes);
  PacketPool(const PacketPool&) = delete;
  PacketPool& operator=(const PacketPool&) = delete;

  // A free slot, or nullopt when every slot is in flight (counted as exhaustion).
  std::optional<std::uint32_t> acquire();
  // Sets how many consumers must release the slot before it is free again (>= 1).
  void publish(std::uint32_t handle, std::uint32_t consumers);
  void release(std::uint32_t handle);

  PacketSlot& slot(std::uint32_t handle) { return slots_[handle]; }
  const PacketSlot& slot(std::uint32_t handle) const { return slots_[handle]; }
  std::span<std::byte> writable(std::uint32_t handle) { return {slots_[handle].data, slot_capacity_}; }
  RawPacketView view(std::uint32_t handle) const;

  std::uint32_t slot_capacity() const { return slot_capacity_; }
  std::uint32_t slot_count() const { return static_cast<std::uint32_t>(slots_.size()); }
  std::uint32_t in_flight() const { return in_flight_.load(std::memory_order_relaxed); }
  std::uint64_t exhausted_count() const { return exhausted_.load(std::memory_order_relaxed); }
  const std::string& name() const { return name_; }

 private:
  using FreeList = atomic_queue::AtomicQueueB<std::uint32_t, std::allocator<std::uint32_t>, kNil, true, false, false>;

  std::string name_;
  std::uint32_t slot_capacity_;
  std::unique_ptr<std::byte[]> storage_;
  std::vector<PacketSlot> slots_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> references_;
  FreeList free_;
  std::atomic<std::uint32_t> in_flight_{0};
  std::atomic<std::uint64_t> exhausted_{0};
  std::uint64_t next_sequence_ = 0;  // producer thread only
};

}  // namespace cairn
