#pragma once
// The two-level TSDF of thesis 5.5.3: a fine and a coarse grid with the same truncation distance
// relative to their resolution, updated with the same beams. Registration evaluates each point on the
// finest grid whose trilinear interpolation is valid (and inside its truncation band), which gives precise gradients near surfaces and a
// wide, coarse convergence basin elsewhere. A single-resolution map (for the ablation) is the same class
// with `levels = 1`.

#include <optional>
#include <span>
#include <vector>

#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"

namespace cairn::mapping {

struct MultiResolutionTsdf3dOptions {
  double finest_resolution_m = 0.1;
  int levels = 2;                        // 1 = single resolution
  double level_scale = 3.0;              // each coarser level has this many times the voxel size
  double relative_truncation = 3.0;      // tau = this x resolution, on every level
};

struct MultiResolutionSample3d {
  TsdfSample3d sample;
  int level = 0;  // 0 = finest
};

class MultiResolutionTsdf3d {
 public:
  // Throws std::invalid_argument for levels < 1, level_scale <= 1 (with levels > 1) or non-positive sizes.
  explicit MultiResolutionTsdf3d(const MultiResolutionTsdf3dOptions& options);

  int level_count() const { return static_cast<int>(levels_.size()); }
  const TsdfGrid3d& level(int i) const { return levels_.at(static_cast<std::size_t>(i)); }
  TsdfGrid3d& mutable_level(int i) { return levels_.at(static_cast<std::size_t>(i)); }

  // Inserts into every level (see TsdfRangeInserter3d::insert for the spans).
  TsdfInsertionStats insert(const TsdfRangeInserter3d& inserter, std::span<const Eigen::Vector3d> ends_in_map,
                            std::span<const Eigen::Vector3d> origins_in_map, std::span<const Eigen::Vector3d> normals_in_map);

  // The finest level with a valid interpolation at the point that is not saturated at its truncation
  // value (carved free space has no gradient); the coarsest level answers even when saturated;
  // nullopt if no level is valid.
  std::optional<MultiResolutionSample3d> interpolate(const Eigen::Vector3d& point_in_map) const;

  std::size_t memory_bytes() const;

  // A deep copy of levels first_level .. level_count() - 1 (its level 0 is this map's first_level):
  // the coarse part a loop-closure search keeps of a finished submap. Throws std::out_of_range for a
  // level outside [0, level_count()).
  MultiResolutionTsdf3d copy_of_levels(int first_level) const;

 private:
  MultiResolutionTsdf3d() = default;

  std::vector<TsdfGrid3d> levels_;
};

}  // namespace cairn::mapping
