#include "cairn/core/packet_pool.h"

#include <cstring>
#include <stdexcept>

namespace cairn {

PacketPool::PacketPool(std::string name, std::uint32_t slot_count, std::uint32_t slot_capacity_bytes)
    : name_(std::move(name)),
      slot_capacity_(slot_capacity_bytes),
      storage_(new std::byte[static_cast<std::size_t>(slot_count) * slot_capacity_bytes]),
      slots_(slot_count),
      references_(new std::atomic<std::uint32_t>[slot_count]),
      free_(slot_count) {
  if (slot_count == 0 || slot_capacity_bytes == 0) {
    throw std::invalid_argument("packet pool '" + name_ + "' needs at least one slot of at least one byte");
  }
  // Touch the memory now so the first packets do not page-fault on the hot path.
  std::memset(storage_.get(), 0, static_cast<std::size_t>(slot_count) * slot_capacity_bytes);
  for (std::uint32_t i = 0; i < slot_count; ++i) {
    slots_[i].data = storage_.get() + static_cast<std::size_t>(i) * slot_capacity_bytes;
    references_[i].store(0, std::memory_order_relaxed);
    free_.push(i);
  }
}

std::optional<std::uint32_t> PacketPool::acquire() {
  std::uint32_t handle = kNil;
  if (!free_.try_pop(handle)) {
    exhausted_.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  in_flight_.fetch_add(1, std::memory_order_relaxed);
  PacketSlot& s = slots_[handle];
  s.size = 0;
  s.sequence = next_sequence_++;
  return handle;
}

void PacketPool::publish(std::uint32_t handle, std::uint32_t consumers) {
  references_[handle].store(consumers == 0 ? 1 : consumers, std::memory_order_release);
}

void PacketPool::release(std::uint32_t handle) {
  if (references_[handle].fetch_sub(1, std::memory_order_acq_rel) == 1) {
    in_flight_.fetch_sub(1, std::memory_order_relaxed);
    free_.push(handle);
  }
}

RawPacketView PacketPool::view(std::uint32_t handle) const {
  const PacketSlot& s = slots_[handle];
  return RawPacketView{s.stream_id, s.kind, s.receive_time, std::span<const std::byte>(s.data, s.size)};
}

}  // namespace cairn
