#pragma once
// Open-addressing hash index from VoxelKey to a dense uint32 index (the position of the voxel's record in
// its owner's array). The owner keeps records in insertion order; this index only finds them, so the
// order in which records come out never depends on the table's capacity or on hash values.
//
// Linear probing over a power-of-two slot array; each slot stores the full key and the index, so keys
// whose hashes collide (in the bucket or in all 64 bits) are told apart by comparing keys. The table
// doubles when it would exceed a load factor of 0.7; `reserve` sizes it once up front so a long
// accumulation does not rehash again and again. There is no erase (maps only grow; `clear` empties all).
//
// Hash is a functor `std::uint64_t(const VoxelKey&)`; it is a parameter so tests can force collisions.
// Not thread-safe: one writer, or any number of readers while nobody writes.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cairn/mapping/voxel_key.h"

namespace cairn::mapping {

template <typename Hash = VoxelKeyHash>
class VoxelHashIndex {
 public:
  // Returned by find() for an absent key; never a valid index.
  static constexpr std::uint32_t kNotFound = std::numeric_limits<std::uint32_t>::max();

  struct Slot {
    VoxelKey key;
    std::uint32_t index = kNotFound;  // kNotFound marks an empty slot
  };

  VoxelHashIndex() = default;
  explicit VoxelHashIndex(Hash hash) : hash_(std::move(hash)) {}

  // Grows the slot array so that `keys` keys fit without another rehash. Never shrinks. Throws
  // std::length_error if `keys` exceeds what a uint32 index can name.
  void reserve(std::size_t keys) {
    if (keys > kMaxKeys) throw std::length_error("VoxelHashIndex: cannot hold more than 2^32 - 1 keys");
    const std::size_t needed = slots_for(keys);
    if (needed > slots_.size()) rehash(needed);
  }

  // Index stored for `key`, or kNotFound.
  std::uint32_t find(const VoxelKey& key) const {
    if (slots_.empty()) return kNotFound;
    for (std::size_t i = bucket(key);; i = (i + 1) & mask_) {
      const Slot& slot = slots_[i];
      if (slot.index == kNotFound) return kNotFound;
      if (slot.key == key) return slot.index;
    }
  }

  // If `key` is present returns {its index, false}; otherwise stores `index_if_new` for it and returns
  // {index_if_new, true}. `index_if_new` must not be kNotFound. May allocate when the table grows.
  std::pair<std::uint32_t, bool> find_or_insert(const VoxelKey& key, std::uint32_t index_if_new) {
    if (slots_for(size_ + 1) > slots_.size()) rehash(slots_for(size_ + 1));
    for (std::size_t i = bucket(key);; i = (i + 1) & mask_) {
      Slot& slot = slots_[i];
      if (slot.index == kNotFound) {
        slot.key = key;
        slot.index = index_if_new;
        ++size_;
        return {index_if_new, true};
      }
      if (slot.key == key) return {slot.index, false};
    }
  }

  // Hints the CPU to fetch the home slot of `key`; no effect on contents. Lets a caller overlap the
  // cache misses of a batch of lookups.
  void prefetch(const VoxelKey& key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[bucket(key)]);
  }

  // Bucket (home slot) of `key` for the current capacity; exposed so tests can build colliding keys.
  std::size_t bucket(const VoxelKey& key) const { return static_cast<std::size_t>(hash_(key)) & mask_; }

  // Removes every key; keeps the slot array.
  void clear() {
    for (Slot& slot : slots_) slot.index = kNotFound;
    size_ = 0;
  }

  std::size_t size() const { return size_; }
  std::size_t bucket_count() const { return slots_.size(); }
  std::size_t memory_bytes() const { return slots_.capacity() * sizeof(Slot); }

 private:
  static constexpr std::size_t kMaxKeys = std::numeric_limits<std::uint32_t>::max() - 1;

  // Smallest power of two >= 16 that holds `keys` at load factor <= 0.7.
  static std::size_t slots_for(std::size_t keys) {
    const std::size_t minimum = (keys * 10 + 6) / 7;
    return std::bit_ceil(minimum < 16 ? std::size_t{16} : minimum);
  }

  void rehash(std::size_t new_slot_count) {
    std::vector<Slot> old = std::exchange(slots_, std::vector<Slot>(new_slot_count));
    mask_ = new_slot_count - 1;
    for (const Slot& slot : old) {
      if (slot.index == kNotFound) continue;
      std::size_t i = bucket(slot.key);
      while (slots_[i].index != kNotFound) i = (i + 1) & mask_;
      slots_[i] = slot;
    }
  }

  Hash hash_{};
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace cairn::mapping
