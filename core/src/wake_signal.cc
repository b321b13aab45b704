#include "cairn/core/wake_signal.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace cairn {
namespace {
long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t value, const timespec* timeout) {
  // std::atomic<uint32_t> is layout-compatible with uint32_t on Linux (lock-free, no padding).
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, value, timeout, nullptr, 0);
}
}  // namespace

void WakeSignal::notify() {
  counter_.fetch_add(1, std::memory_order_acq_rel);
  if (sleepers_.load(std::memory_order_acquire) != 0) {
    futex(&counter_, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr);
  }
}

void WakeSignal::wait_for(std::uint32_t seen_epoch, Duration timeout) {
  sleepers_.fetch_add(1, std::memory_order_acq_rel);
  if (counter_.load(std::memory_order_acquire) == seen_epoch) {
    const std::int64_t ns = timeout.ns() > 0 ? timeout.ns() : 0;
    const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    futex(&counter_, FUTEX_WAIT_PRIVATE, seen_epoch, &ts);
  }
  sleepers_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace cairn
