#pragma once
// A planar truncated signed distance field (thesis 5.5.2, eq. 5.6) on a regular grid of square cells,
// stored sparsely in 16 x 16-cell blocks that are allocated on first write. Each cell holds the
// running weighted mean of the signed distance (metres, positive in front of a surface, i.e. on the
// sensor side) and its accumulated weight; weight 0 means "never observed".
//
// Cell (i, j) covers [i r, (i+1) r) x [j r, (j+1) r) in the map frame, its value lives at its centre.
// Not thread-safe: one writer, or readers only.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>

#include <Eigen/Core>

namespace cairn::mapping {

struct TsdfCell2d {
  float sdf_m = 0.0F;
  float weight = 0.0F;  // 0 = unknown
};

struct TsdfGrid2dOptions {
  double resolution_m = 0.05;           // cell edge length
  double truncation_distance_m = 0.15;  // tau of eq. 5.6; stored distances lie in [-tau, tau]
};

// Bilinear interpolation result: the distance and its gradient in the map frame (1/1, i.e. m/m).
struct TsdfSample2d {
  double sdf_m = 0.0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
};

class TsdfGrid2d {
 public:
  static constexpr int kBlockEdgeCells = 16;

  // Throws std::invalid_argument unless resolution_m > 0 and truncation_distance_m > 0.
  explicit TsdfGrid2d(const TsdfGrid2dOptions& options);

  double resolution_m() const { return resolution_m_; }
  double truncation_distance_m() const { return truncation_distance_m_; }

  // Inline: called per cell of every ray and per point of every match.
  Eigen::Vector2i cell_index(const Eigen::Vector2d& point_in_map) const {
    return {static_cast<int>(std::floor(point_in_map.x() / resolution_m_)),
            static_cast<int>(std::floor(point_in_map.y() / resolution_m_))};
  }
  Eigen::Vector2d cell_center(const Eigen::Vector2i& index) const {
    return {(index.x() + 0.5) * resolution_m_, (index.y() + 0.5) * resolution_m_};
  }

  // Null if the cell was never allocated (its block does not exist); an allocated cell may still be
  // unknown (weight 0).
  const TsdfCell2d* find(const Eigen::Vector2i& index) const;
  // Allocates the block if needed.
  TsdfCell2d& cell(const Eigen::Vector2i& index);

  // The last block a run of accesses touched, so consecutive accesses inside one block (a ray walk, one
  // scan's points) cost one hash look-up. Owned by the caller (keeps the grid's readers thread-safe);
  // valid while no block is removed (blocks are never removed).
  struct BlockCursor {
    Eigen::Vector2i block{std::numeric_limits<int>::min(), std::numeric_limits<int>::min()};
    TsdfCell2d* cells = nullptr;  // null: the block does not exist (find) / not yet looked up
    bool looked_up = false;
  };
  const TsdfCell2d* find(const Eigen::Vector2i& index, BlockCursor& cursor) const;
  TsdfCell2d& cell(const Eigen::Vector2i& index, BlockCursor& cursor);

  // Bilinear interpolation between the four cell centres around the point (the 2D form of the
  // thesis' trilinear interpolation, eq. 5.12); nullopt unless all four cells are known.
  std::optional<TsdfSample2d> interpolate(const Eigen::Vector2d& point_in_map) const;

  std::size_t block_count() const { return blocks_.size(); }

  // Serialization (mapping/slam2d/slam_2d_state_file.h): visits every allocated block as
  // f(block index, its kBlockEdgeCells^2 cells row-major, cell (bx*16 + lx, by*16 + ly) at ly*16 + lx),
  // in hash order (callers sort for a stable layout).
  template <typename F>
  void for_each_block(F&& f) const {
    for (const auto& [key, block] : blocks_) {
      const Eigen::Vector2i index(static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32U)),
                                  static_cast<std::int32_t>(static_cast<std::uint32_t>(key & 0xFFFFFFFFU)));
      f(index, static_cast<const TsdfCell2d*>(block->cells));
    }
  }
  // The cells of a block (allocated if needed), for loading a saved grid.
  TsdfCell2d* block_cells(const Eigen::Vector2i& block);
  std::size_t known_cell_count() const;

 private:
  struct Block {
    TsdfCell2d cells[kBlockEdgeCells * kBlockEdgeCells];
  };
  static std::uint64_t block_key(const Eigen::Vector2i& block);

  double resolution_m_;
  double truncation_distance_m_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Block>> blocks_;
};

}  // namespace cairn::mapping
