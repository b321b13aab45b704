#pragma once
// Precomputed bounding grids for branch-and-bound scan matching on a 2D TSDF (thesis 5.6.2,
// eqs. 5.21-5.22). Height 0 holds a(c) = min(|sdf(c)|, tau) for a known cell c and tau for an unknown
// one (unknown counts as "as far from a surface as the map can say", so it never lowers a bound).
// Height h holds, for cell (i, j), the minimum of a over the 2^h x 2^h cells [i, i + 2^h) x
// [j, j + 2^h) (eq. 5.21), built from height h - 1 by a min over four shifted windows, O(cells) per
// height. Every cell outside the stored box reads tau, so queries anywhere are valid lower bounds.
//
// Dense storage over the given cell box plus 2^h - 1 cells of margin towards -x and -y per height.
// Immutable after construction; thread-safe for concurrent reads.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

namespace cairn::mapping {

// Inclusive box of cell indices.
struct CellBox2d {
  Eigen::Vector2i min = Eigen::Vector2i::Zero();
  Eigen::Vector2i max = Eigen::Vector2i::Zero();
  int width() const { return max.x() - min.x() + 1; }
  int height() const { return max.y() - min.y() + 1; }
};

// Box around every known cell (weight > 0) of `grid`, or nullopt if it has none. TsdfGrid2d does not
// expose its blocks, so blocks are probed within probe_half_extent_m of the grid origin (cost: one
// hash lookup per block of that square); known cells beyond it are missed.
std::optional<CellBox2d> known_cell_bounds(const TsdfGrid2d& grid, double probe_half_extent_m);

class MinAbsTsdfPyramid2d {
 public:
  // Throws std::invalid_argument for num_heights outside [1, 16] or an empty box.
  MinAbsTsdfPyramid2d(const TsdfGrid2d& grid, const CellBox2d& box, int num_heights);

  int num_heights() const { return static_cast<int>(levels_.size()); }
  double resolution_m() const { return resolution_m_; }
  float truncation_distance_m() const { return tau_; }
  const CellBox2d& box() const { return box_; }

  // Eq. 5.21 at `height` (0 .. num_heights - 1): min over [cell, cell + 2^height) of min(|sdf|, tau).
  float value(int height, const Eigen::Vector2i& cell) const {
    const Level& l = levels_[static_cast<std::size_t>(height)];
    const int x = cell.x() - l.origin_x;
    const int y = cell.y() - l.origin_y;
    if (x < 0 || y < 0 || x >= l.width || y >= l.height) return tau_;
    return l.values[static_cast<std::size_t>(y) * static_cast<std::size_t>(l.width) + static_cast<std::size_t>(x)];
  }
  // Whether the finest cell was observed (weight > 0).
  bool known(const Eigen::Vector2i& cell) const;
  // Mean of value(height, c + offset) over the cells, summed in order; +infinity as soon as the sum
  // shows the mean is above `cutoff` (infinite cutoff: never). See mean_pyramid_value_below().
  double mean_value_below(int height, std::span<const Eigen::Vector2i> cells, const Eigen::Vector2i& offset,
                          double cutoff) const;

 private:
  struct Level {
    int origin_x = 0;
    int origin_y = 0;
    int width = 0;
    int height = 0;
    std::vector<float> values;
  };
  double resolution_m_;
  float tau_;
  CellBox2d box_;
  std::vector<Level> levels_;
  std::vector<std::uint8_t> known_;  // finest level, over box_
};

// Cell of every point of a scan placed at T_map_sensor (floor of p / resolution): the discretised
// scan of the branch-and-bound search (thesis: nearest-neighbour lookup Phi_N).
std::vector<Eigen::Vector2i> discretize_scan(std::span<const Eigen::Vector2d> points_in_sensor,
                                             const Rigid2d& T_map_sensor, double resolution_m);

// Mean over the scan cells shifted by `offset` of pyramid.value(height, cell + offset): at height 0
// the score of that leaf (mean |TSDF|, eq. 5.17 divided by K), above it the bound of eq. 5.22 (over
// K) for the node covering offsets [offset, offset + 2^height). Empty scan: tau.
double mean_pyramid_value(const MinAbsTsdfPyramid2d& pyramid, int height, std::span<const Eigen::Vector2i> scan_cells,
                          const Eigen::Vector2i& offset);

// The same, but stops summing once the mean cannot come out below `cutoff` (the values are >= 0) and
// then returns +infinity: for branch and bound, where such a node is pruned anyway. A mean below
// `cutoff` is returned exactly as mean_pyramid_value() computes it.
double mean_pyramid_value_below(const MinAbsTsdfPyramid2d& pyramid, int height,
                                std::span<const Eigen::Vector2i> scan_cells, const Eigen::Vector2i& offset,
                                double cutoff);

}  // namespace cairn::mapping
