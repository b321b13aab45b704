#pragma once
// A 2D submap (thesis 5.6, after Cartographer): a small, locally consistent TSDF built from a fixed
// number of consecutive scans, kept at two resolutions with the same relative truncation
// (tau = truncation_cells * resolution), the coarse one for the first, wide-basin registration step
// and the branch-and-bound search, the fine one for refinement. The grids live in the submap frame
// (origin at T_local_submap), so moving the submap in the pose graph never requires re-insertion.
// After `insertions_per_submap` insertions the submap is finished: immutable from then on, so
// concurrent readers (constraint search jobs) need no lock.
// Not thread-safe while it is being written.

#include <cstddef>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/transform.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_range_inserter_2d.h"

namespace cairn::mapping {

struct Submap2dOptions {
  double fine_resolution_m = 0.05;
  double coarse_resolution_m = 0.1;
  double truncation_cells = 3.0;       // tau = truncation_cells * resolution, at both resolutions
  std::size_t insertions_per_submap = 40;
  TsdfRangeInserter2dOptions inserter;
};

class Submap2d {
 public:
  // Throws std::invalid_argument for non-positive resolutions or truncation, or 0 insertions.
  Submap2d(const Rigid2d& T_local_submap, const Submap2dOptions& options);

  const Rigid2d& T_local_submap() const { return T_local_submap_; }
  const TsdfGrid2d& fine() const { return fine_; }
  const TsdfGrid2d& coarse() const { return coarse_; }
  std::size_t insertion_count() const { return insertions_; }
  bool finished() const { return insertions_ >= insertions_per_submap_; }

  // Inserts beam end points (sensor frame) seen from T_local_sensor into both grids. Ignored (returns
  // false) once finished.
  bool insert(std::span<const Eigen::Vector2d> points_in_sensor, const Rigid2d& T_local_sensor);

  // Inclusive ranges of cell indices that insertions may have touched (empty boxes before the first
  // insertion), in the submap frame, per grid.
  const Eigen::AlignedBox2i& fine_cell_bounds() const { return fine_bounds_; }
  const Eigen::AlignedBox2i& coarse_cell_bounds() const { return coarse_bounds_; }

  // Loading a saved map only (mapping/slam2d/slam_2d_state_file.h): the grids to fill and the
  // counters to restore; the submap is then as it was when saved.
  TsdfGrid2d& fine_for_restore() { return fine_; }
  TsdfGrid2d& coarse_for_restore() { return coarse_; }
  void restore_counters(std::size_t insertions, const Eigen::AlignedBox2i& fine_bounds,
                        const Eigen::AlignedBox2i& coarse_bounds) {
    insertions_ = insertions;
    fine_bounds_ = fine_bounds;
    coarse_bounds_ = coarse_bounds;
  }

 private:
  Rigid2d T_local_submap_;
  std::size_t insertions_per_submap_;
  TsdfRangeInserter2d inserter_;
  TsdfGrid2d fine_;
  TsdfGrid2d coarse_;
  std::size_t insertions_ = 0;
  Eigen::AlignedBox2i fine_bounds_;
  Eigen::AlignedBox2i coarse_bounds_;
};

}  // namespace cairn::mapping
