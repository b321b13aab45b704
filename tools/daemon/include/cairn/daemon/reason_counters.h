#pragma once
// Per-reason error counters of a decoder stage: a fixed enum of reasons, one relaxed atomic each, so
// the stage thread counts an error without a lock or an allocation and the health monitor / summary
// read them at any time. `Reason` is an enum class with values 0…N−1 and a `to_string(Reason)`.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace cairn::daemon {

template <typename Reason, std::size_t N>
class ReasonCounters {
 public:
  void count(Reason reason, std::uint64_t n = 1) {
    counts_[static_cast<std::size_t>(reason)].fetch_add(n, std::memory_order_relaxed);
    total_.fetch_add(n, std::memory_order_relaxed);
  }
  std::uint64_t operator[](Reason reason) const {
    return counts_[static_cast<std::size_t>(reason)].load(std::memory_order_relaxed);
  }
  std::uint64_t total() const { return total_.load(std::memory_order_relaxed); }
  // Non-zero counts by reason name (for summary.json; allocates, not for the hot path).
  std::map<std::string, std::uint64_t> by_name() const {
    std::map<std::string, std::uint64_t> out;
    for (std::size_t i = 0; i < N; ++i) {
      const std::uint64_t n = counts_[i].load(std::memory_order_relaxed);
      if (n > 0) out[to_string(static_cast<Reason>(i))] = n;
    }
    return out;
  }

 private:
  std::array<std::atomic<std::uint64_t>, N> counts_{};
  std::atomic<std::uint64_t> total_{0};
};

}  // namespace cairn::daemon
