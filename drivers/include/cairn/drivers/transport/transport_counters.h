#pragma once
// Per-reason counters of one transport. The receiving thread increments them (relaxed atomics, no
// locks, no allocation); the health thread reads a consistent-enough snapshot() at any time.

#include <atomic>
#include <cstdint>

namespace cairn::drivers {

struct TransportCountsSnapshot {
  std::uint64_t packets = 0;          // datagrams / read chunks / CAN frames delivered with kOk
  std::uint64_t bytes = 0;            // payload bytes delivered with kOk
  std::uint64_t timeouts = 0;         // receive calls that returned kTimeout
  std::uint64_t truncated = 0;        // datagrams/frames larger than the caller's buffer
  std::uint64_t kernel_drops = 0;     // packets the kernel dropped on the socket queue (SO_RXQ_OVFL)
  std::uint64_t interrupted = 0;      // EINTR (reported to the caller as kTimeout)
  std::uint64_t os_errors = 0;        // any other failing syscall (kError)
  std::uint64_t disconnects = 0;      // hang-ups / EIO / ENODEV / ENETDOWN (kDisconnected)
  std::uint64_t error_frames = 0;     // CAN error frames (CAN_ERR_FLAG), still delivered as kOk
  std::uint64_t malformed = 0;        // CAN reads whose size is neither CAN_MTU nor CANFD_MTU
  std::uint64_t clock_fallbacks = 0;  // kernel timestamp missing or implausible; stamped after read
};

class TransportCounters {
 public:
  void add_packet(std::uint64_t bytes) {
    packets_.fetch_add(1, std::memory_order_relaxed);
    bytes_.fetch_add(bytes, std::memory_order_relaxed);
  }
  void add_timeout() { timeouts_.fetch_add(1, std::memory_order_relaxed); }
  void add_truncated() { truncated_.fetch_add(1, std::memory_order_relaxed); }
  // The kernel reports the socket's cumulative drop count; keep the largest value seen.
  void set_kernel_drops(std::uint64_t cumulative) {
    std::uint64_t seen = kernel_drops_.load(std::memory_order_relaxed);
    while (cumulative > seen &&
           !kernel_drops_.compare_exchange_weak(seen, cumulative, std::memory_order_relaxed)) {
    }
  }
  void add_interrupted() { interrupted_.fetch_add(1, std::memory_order_relaxed); }
  void add_os_error() { os_errors_.fetch_add(1, std::memory_order_relaxed); }
  void add_disconnect() { disconnects_.fetch_add(1, std::memory_order_relaxed); }
  void add_error_frame() { error_frames_.fetch_add(1, std::memory_order_relaxed); }
  void add_malformed() { malformed_.fetch_add(1, std::memory_order_relaxed); }
  void add_clock_fallback() { clock_fallbacks_.fetch_add(1, std::memory_order_relaxed); }

  TransportCountsSnapshot snapshot() const {
    TransportCountsSnapshot s;
    s.packets = packets_.load(std::memory_order_relaxed);
    s.bytes = bytes_.load(std::memory_order_relaxed);
    s.timeouts = timeouts_.load(std::memory_order_relaxed);
    s.truncated = truncated_.load(std::memory_order_relaxed);
    s.kernel_drops = kernel_drops_.load(std::memory_order_relaxed);
    s.interrupted = interrupted_.load(std::memory_order_relaxed);
    s.os_errors = os_errors_.load(std::memory_order_relaxed);
    s.disconnects = disconnects_.load(std::memory_order_relaxed);
    s.error_frames = error_frames_.load(std::memory_order_relaxed);
    s.malformed = malformed_.load(std::memory_order_relaxed);
    s.clock_fallbacks = clock_fallbacks_.load(std::memory_order_relaxed);
    return s;
  }

 private:
  std::atomic<std::uint64_t> packets_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> timeouts_{0};
  std::atomic<std::uint64_t> truncated_{0};
  std::atomic<std::uint64_t> kernel_drops_{0};
  std::atomic<std::uint64_t> interrupted_{0};
  std::atomic<std::uint64_t> os_errors_{0};
  std::atomic<std::uint64_t> disconnects_{0};
  std::atomic<std::uint64_t> error_frames_{0};
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<std::uint64_t> clock_fallbacks_{0};
};

}  // namespace cairn::drivers
