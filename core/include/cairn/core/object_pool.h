#pragma once
// A fixed set of preallocated objects (e.g. point clouds with reserved capacity) handed between
// threads by 32-bit handle. acquire() and release() are lock-free and may be called from any thread.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <atomic_queue/atomic_queue.h>

namespace cairn {

template <typename T>
class ObjectPool {
 public:
  static constexpr std::uint32_t kNil = UINT32_MAX;

  // `make` builds each object once, up front (reserve capacity there).
  ObjectPool(std::uint32_t count, const std::function<T()>& make) : free_(count) {
    objects_.reserve(count);
    for (std::uint32_t i = 0; i < count; ++i) {
      objects_.push_back(make());
      free_.push(i);
    }
  }

  std::optional<std::uint32_t> acquire() {
    std::uint32_t handle = kNil;
    if (!free_.try_pop(handle)) return std::nullopt;
    return handle;
  }
  void release(std::uint32_t handle) { free_.push(handle); }

  T& operator[](std::uint32_t handle) { return objects_[handle]; }
  const T& operator[](std::uint32_t handle) const { return objects_[handle]; }
  std::uint32_t size() const { return static_cast<std::uint32_t>(objects_.size()); }

 private:
  std::vector<T> objects_;
  atomic_queue::AtomicQueueB<std::uint32_t, std::allocator<std::uint32_t>, kNil, true, false, false> free_;
};

}  // namespace cairn
