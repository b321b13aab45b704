#pragma once
// Integer coordinates of a cubic voxel and the hash used to bucket them.
//
// A point p (metres, any frame) lies in voxel k = floor(p * (1 / voxel_size_m)) per axis: floor, not
// truncation, so the cells either side of zero are -1 and 0 and every cell has the same size.
//
// The hash multiplies each coordinate by a distinct odd 64-bit constant, adds them, and runs the
// MurmurHash3 64-bit finaliser over the sum. The finaliser matters: the classic
// `x*73856093 ^ y*19349663 ^ z*83492791` leaves structure in the low bits, and a power-of-two table
// takes its bucket from exactly those bits, so dense scans of neighbouring voxels pile into clusters.

#include <cstdint>

namespace cairn::mapping {

struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;

  friend constexpr bool operator==(const VoxelKey&, const VoxelKey&) = default;
};

// Pure function of the key; identical on every run and platform (no per-process seed), so hash tables
// built from the same inserts have the same layout.
constexpr std::uint64_t voxel_key_hash(const VoxelKey& key) {
  // Conversions int32 -> uint32 -> uint64 are well defined (modular) and keep all 32 bits of each axis.
  std::uint64_t h = static_cast<std::uint64_t>(static_cast<std::uint32_t>(key.x)) * 0x9E3779B97F4A7C15ULL +
                    static_cast<std::uint64_t>(static_cast<std::uint32_t>(key.y)) * 0xC2B2AE3D27D4EB4FULL +
                    static_cast<std::uint64_t>(static_cast<std::uint32_t>(key.z)) * 0x165667B19E3779F9ULL;
  // MurmurHash3 fmix64: every input bit affects every output bit.
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ULL;
  h ^= h >> 33;
  return h;
}

struct VoxelKeyHash {
  constexpr std::uint64_t operator()(const VoxelKey& key) const { return voxel_key_hash(key); }
};

}  // namespace cairn::mapping
