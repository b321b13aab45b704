#pragma once
// A lock-free single-slot mailbox for one producer and one consumer that only care about the newest
// value (a triple buffer). The producer fills write_slot() in place and publish()es it; the consumer
// take()s the newest published value, if any arrived since its last take. Neither side ever waits for
// the other, and a slow or absent consumer costs the producer nothing: older unread values are simply
// overwritten. The three T are constructed once up front (reserve their capacity there), so steady-state
// use performs no allocation as long as the values keep fitting their capacity.
//
// Contract: exactly one producer thread calls write_slot()/publish(); exactly one consumer thread calls
// take()/read_slot(). The reference returned by write_slot() is valid until publish(); the one returned by
// take()/read_slot() until the next take().

#include <atomic>
#include <cstdint>
#include <utility>

namespace cairn {

template <typename T>
class LatestValueMailbox {
 public:
  LatestValueMailbox() = default;
  // All three buffers start as copies of `prototype`. (A copied std::vector does not keep its reserved
  // capacity: containers reach their steady size during warm-up and are reused from then on.)
  explicit LatestValueMailbox(const T& prototype) : buffers_{prototype, prototype, prototype} {}
  LatestValueMailbox(const LatestValueMailbox&) = delete;
  LatestValueMailbox& operator=(const LatestValueMailbox&) = delete;

  // Producer: the buffer to fill next. It holds an old value (reuse its capacity, overwrite every field).
  T& write_slot() { return buffers_[write_]; }

  // Producer: makes the filled write_slot() the newest value.
  void publish() {
    const std::uint32_t previous =
        middle_.exchange(static_cast<std::uint32_t>(write_) | kFresh, std::memory_order_acq_rel);
    write_ = previous & kIndexMask;
    published_.fetch_add(1, std::memory_order_relaxed);
  }

  // Consumer: the newest value published since the last take(), or nullptr when there is none.
  const T* take() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return nullptr;
    const std::uint32_t previous = middle_.exchange(read_, std::memory_order_acq_rel);
    read_ = previous & kIndexMask;
    return &buffers_[read_];
  }
  // Consumer: the value returned by the last take() (a default or prototype value before the first).
  const T& read_slot() const { return buffers_[read_]; }

  // Any thread: how many values were published in total.
  std::uint64_t published_count() const { return published_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kFresh = 4;
  static constexpr std::uint32_t kIndexMask = 3;

  T buffers_[3]{};
  std::uint32_t write_ = 0;                  // producer-owned
  std::uint32_t read_ = 1;                   // consumer-owned
  std::atomic<std::uint32_t> middle_{2};     // index of the hand-over buffer | kFresh when unread
  std::atomic<std::uint64_t> published_{0};
};

}  // namespace cairn
