#pragma once
// A volumetric truncated signed distance field (thesis 5.5.2, eq. 5.6) on a regular grid of cubic
// voxels, stored sparsely in 8 x 8 x 8-voxel blocks allocated on first write, so the map grows without
// bounds. Each voxel holds the running weighted mean of the signed distance (metres, positive in front
// of a surface, i.e. on the sensor side) and its accumulated weight; weight 0 means "never observed".
//
// Voxel (i, j, k) covers [i r, (i+1) r) x [j r, (j+1) r) x [k r, (k+1) r); its value lives at its
// centre. Block coordinates must fit in 21 signed bits (+-1M blocks, i.e. +-400 km at 5 cm voxels).
// Not thread-safe: one writer, or any number of readers while nobody writes.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>

#include <Eigen/Core>

namespace cairn::mapping {

struct TsdfVoxel {
  float sdf_m = 0.0F;
  float weight = 0.0F;  // 0 = unknown
};

struct TsdfGrid3dOptions {
  double resolution_m = 0.1;           // voxel edge length
  double truncation_distance_m = 0.3;  // tau of eq. 5.6; stored distances lie in [-tau, tau]
};

// Trilinear interpolation result: the distance and its gradient in the map frame (m/m).
struct TsdfSample3d {
  double sdf_m = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

class TsdfGrid3d {
 public:
  static constexpr int kBlockEdgeVoxels = 8;
  static constexpr int kBlockShift = 3;  // log2(kBlockEdgeVoxels)
  static constexpr int kBlockVoxels = kBlockEdgeVoxels * kBlockEdgeVoxels * kBlockEdgeVoxels;

  struct Block {
    TsdfVoxel voxels[kBlockVoxels];
  };

  // Throws std::invalid_argument unless resolution_m > 0 and truncation_distance_m > 0.
  explicit TsdfGrid3d(const TsdfGrid3dOptions& options);

  double resolution_m() const { return resolution_m_; }
  double truncation_distance_m() const { return truncation_distance_m_; }

  Eigen::Vector3i voxel_index(const Eigen::Vector3d& point_in_map) const { return voxel_index(point_in_map, resolution_m_); }
  // The voxel of edge `resolution_m` holding the point (floor per axis; shared with ProbabilityGrid3d).
  static Eigen::Vector3i voxel_index(const Eigen::Vector3d& p, double resolution_m) {
    return {static_cast<int>(std::floor(p.x() / resolution_m)), static_cast<int>(std::floor(p.y() / resolution_m)),
            static_cast<int>(std::floor(p.z() / resolution_m))};
  }
  // Inline: the inserters call it for every voxel a ray crosses.
  Eigen::Vector3d voxel_center(const Eigen::Vector3i& index) const {
    return (index.cast<double>() + Eigen::Vector3d::Constant(0.5)) * resolution_m_;
  }

  // Null if the voxel's block was never allocated; an allocated voxel may still be unknown (weight 0).
  const TsdfVoxel* find(const Eigen::Vector3i& index) const;
  // Allocates the block if needed.
  TsdfVoxel& voxel(const Eigen::Vector3i& index);

  // Write access that remembers the last block: consecutive voxels of a ray mostly share a block, so
  // this skips most hash lookups. Invalidated by nothing (blocks never move or get freed).
  class CachedWriter {
   public:
    explicit CachedWriter(TsdfGrid3d& grid) : grid_(grid) {}
    TsdfVoxel& voxel(const Eigen::Vector3i& index) {
      const Eigen::Vector3i block = block_of(index);
      if (block_ptr_ == nullptr || block != block_) {
        std::unique_ptr<Block>& slot = grid_.blocks_[block_key(block)];
        if (!slot) slot = std::make_unique<Block>();
        block_ptr_ = slot.get();
        block_ = block;
      }
      return block_ptr_->voxels[local_offset(index, block)];
    }

   private:
    TsdfGrid3d& grid_;
    Eigen::Vector3i block_ = Eigen::Vector3i::Zero();
    Block* block_ptr_ = nullptr;
  };

  // Trilinear interpolation between the eight voxel centres around the point; nullopt unless all
  // eight are known (the validity rule of thesis 5.5.3).
  std::optional<TsdfSample3d> interpolate(const Eigen::Vector3d& point_in_map) const;

  // A deep copy (the grid itself is move-only: its blocks are owned).
  TsdfGrid3d clone() const;

  std::size_t block_count() const { return blocks_.size(); }
  std::size_t known_voxel_count() const;
  std::size_t memory_bytes() const;  // blocks plus hash-table nodes, approximately

  // Every allocated block with its block coordinate (for export and submap merging).
  template <typename Visitor>
  void for_each_block(Visitor&& visit) const {
    for (const auto& [key, block] : blocks_) visit(block_coordinate(key), *block);
  }
  static Eigen::Vector3i block_of(const Eigen::Vector3i& v) {
    // Arithmetic shift floors for negative indices (C++20 defines >> on negative values).
    return {v.x() >> kBlockShift, v.y() >> kBlockShift, v.z() >> kBlockShift};
  }
  static int local_offset(const Eigen::Vector3i& v, const Eigen::Vector3i& block) {
    const Eigen::Vector3i l = v - block * kBlockEdgeVoxels;
    return (l.z() * kBlockEdgeVoxels + l.y()) * kBlockEdgeVoxels + l.x();
  }
  // Hash key of a block coordinate and back (shared with ProbabilityGrid3d's blocks).
  static std::uint64_t block_key(const Eigen::Vector3i& block);
  static Eigen::Vector3i block_coordinate(std::uint64_t key);

 private:

  double resolution_m_;
  double truncation_distance_m_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Block>> blocks_;
};

}  // namespace cairn::mapping
