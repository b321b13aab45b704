#pragma once
// Precomputed bounding grids for branch-and-bound scan matching on a 3D TSDF (thesis 5.6.2,
// eqs. 5.21-5.22), the 3D counterpart of MinAbsTsdfPyramid2d. Height 0 holds a(v) = min(|sdf(v)|, tau)
// for a known voxel v and tau for an unknown one (unknown never lowers a bound). Height h holds, for
// voxel (i, j, k), the minimum of a over the 2^h x 2^h x 2^h voxels [i, i + 2^h) x [j, j + 2^h) x
// [k, k + 2^h) (eq. 5.21), built from height h - 1 by a min over the eight corners shifted by
// 2^(h - 1), O(stored voxels) per height.
//
// Storage is sparse, so memory follows the surfaces, not the submap's volume: each height keeps only
// the 8 x 8 x 8-voxel blocks that hold a value below tau (everything else reads tau), as one byte per
// voxel: values quantised downwards in steps of tau / 255 (1.2 mm at tau = 0.3 m), so a stored value
// is never above the true one, scores are at most one step low, and the quantisation commutes with
// the min: height h is exactly the min of the stored height-0 values. Blocks are found through a
// dense table of block indices over the bounding box of each height's stored blocks (4 bytes per 512
// voxels of that box: 0.5 MB per height for 80 m x 80 m x 10 m at 0.1 m), so a lookup is a few
// integer operations and two loads, without hashing. A grid with stray blocks far apart makes that
// box, and the table, large.
//
// Building costs one pass over the grid's blocks for height 0, then per height 8 x 8 block-sized
// min passes per candidate block (candidates: the stored blocks of the height below and their
// neighbours towards -x, -y, -z).
//
// Immutable after construction; thread-safe for concurrent reads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"

namespace cairn::mapping {

class MinAbsTsdfPyramid3d {
 public:
  static_assert(TsdfGrid3d::kBlockEdgeVoxels == 8, "lookups shift by 3 bits per block");
  static constexpr int kBlockEdge = 8;  // same as TsdfGrid3d's blocks
  static constexpr int kBlockVoxels = kBlockEdge * kBlockEdge * kBlockEdge;

  // Reads the grid's allocated blocks (TsdfGrid3d::for_each_block). Throws std::invalid_argument for
  // num_heights outside [1, 12].
  MinAbsTsdfPyramid3d(const TsdfGrid3d& grid, int num_heights);

  int num_heights() const { return static_cast<int>(levels_.size()); }
  double resolution_m() const { return resolution_m_; }
  float truncation_distance_m() const { return tau_; }
  // True when no known voxel of the grid was below tau: every value reads tau.
  bool empty() const { return levels_.front().blocks.empty(); }
  // Stored blocks at a height, and all storage (values plus block tables), bytes.
  std::size_t block_count(int height) const { return levels_[static_cast<std::size_t>(height)].blocks.size(); }
  std::size_t memory_bytes() const;

  // Eq. 5.21 at `height` (0 .. num_heights - 1): min over [voxel, voxel + 2^height) of min(|sdf|, tau),
  // quantised downwards (see above).
  float value(int height, const Eigen::Vector3i& voxel) const {
    const std::uint8_t q = quantized(levels_[static_cast<std::size_t>(height)], voxel);
    return q == kTau ? tau_ : static_cast<float>(q * step_);
  }
  // Mean of value(height, v + offset) over the voxels (summed exactly in quantisation steps, so the
  // order of the points does not matter); +infinity as soon as the partial sum shows the mean is
  // above `cutoff` (infinite cutoff: never). A mean below `cutoff` is returned exactly as
  // mean_value() computes it. Empty span: tau.
  double mean_value_below(int height, std::span<const Eigen::Vector3i> voxels, const Eigen::Vector3i& offset,
                          double cutoff) const;
  // The same without a cutoff: at height 0 the score of a leaf, above it the bound of eq. 5.22 (over K).
  double mean_value(int height, std::span<const Eigen::Vector3i> voxels, const Eigen::Vector3i& offset) const;

 private:
  using Block = std::array<std::uint8_t, kBlockVoxels>;
  struct Level {
    Eigen::Vector3i table_origin = Eigen::Vector3i::Zero();  // block coordinate of table entry 0
    Eigen::Vector3i table_size = Eigen::Vector3i::Zero();    // blocks per axis (0 when empty)
    std::vector<std::int32_t> table;                         // x fastest; -1 = no block (all tau)
    std::vector<Block> blocks;
    std::vector<Eigen::Vector3i> block_coordinates;          // of blocks[i]
  };
  static constexpr std::uint8_t kTau = 255;

  static int local_index(const Eigen::Vector3i& voxel) {
    return (voxel.x() & (kBlockEdge - 1)) + kBlockEdge * ((voxel.y() & (kBlockEdge - 1)) + kBlockEdge * (voxel.z() & (kBlockEdge - 1)));
  }
  // Index into level.blocks of the block holding `block`, or -1.
  static std::int32_t find_block(const Level& level, const Eigen::Vector3i& block) {
    const Eigen::Vector3i b = block - level.table_origin;
    if (static_cast<unsigned>(b.x()) >= static_cast<unsigned>(level.table_size.x()) ||
        static_cast<unsigned>(b.y()) >= static_cast<unsigned>(level.table_size.y()) ||
        static_cast<unsigned>(b.z()) >= static_cast<unsigned>(level.table_size.z())) {
      return -1;
    }
    return level.table[static_cast<std::size_t>(b.x()) +
                       static_cast<std::size_t>(level.table_size.x()) *
                           (static_cast<std::size_t>(b.y()) + static_cast<std::size_t>(level.table_size.y()) * static_cast<std::size_t>(b.z()))];
  }
  static std::uint8_t quantized(const Level& level, const Eigen::Vector3i& voxel) {
    const std::int32_t i = find_block(level, Eigen::Vector3i(voxel.x() >> 3, voxel.y() >> 3, voxel.z() >> 3));
    return i < 0 ? kTau : level.blocks[static_cast<std::size_t>(i)][static_cast<std::size_t>(local_index(voxel))];
  }
  static void build_table(Level& level);

  double resolution_m_;
  float tau_;
  double step_;  // metres per quantisation step
  std::vector<Level> levels_;
};

// Voxel of every point of a scan placed at T_map_sensor (floor of p / resolution): the discretised
// scan of the branch-and-bound search (thesis: nearest-neighbour lookup Phi_N).
std::vector<Eigen::Vector3i> discretize_scan(std::span<const Eigen::Vector3d> points_in_sensor,
                                             const Rigid3d& T_map_sensor, double resolution_m);

// Orders scan voxels block by block: mean_value_below() reads each block's table entry once per run
// of voxels in it, and neighbouring reads share cache lines. The mean does not depend on the order.
void sort_by_block(std::vector<Eigen::Vector3i>& voxels);

}  // namespace cairn::mapping
