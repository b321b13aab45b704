#pragma once
// The two-level TSDF of thesis 5.5.3: a fine and a coarse grid with the same truncation distance
// relative to their resolution, updated with the same beams. Registration evaluates each point on the
// finest grid whose trilinear interpolation is valid (and inside its truncation band), which gives precise gradients near surfaces and a
// wide, coarse convergence basin elsewhere. A single-resolution map (for the ablation) is the same class
// with `levels = 1`.
// Optionally the finest level only takes beams up to finest_max_range_m long (Cartographer limits its
// high-resolution map the same way): far surfaces are seen sparsely and noisily, so at fine voxels
// they cost most of the memory outdoors and add little; the coarser levels still take every beam.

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
  double finest_max_range_m = 0.0;       // level 0 takes only beams at most this long (with levels > 1); 0 = all
};

struct MultiResolutionSample3d {
  TsdfSample3d sample;
  int level = 0;  // 0 = finest
};

class MultiResolutionTsdf3d {
 public:
  // Throws std::invalid_argument for levels < 1, level_scale <= 1 (with levels > 1), non-positive sizes
  // or a negative finest_max_range_m.
  explicit MultiResolutionTsdf3d(const MultiResolutionTsdf3dOptions& options);

  int level_count() const { return static_cast<int>(levels_.size()); }
  const TsdfGrid3d& level(int i) const { return levels_.at(static_cast<std::size_t>(i)); }
  TsdfGrid3d& mutable_level(int i) { return levels_.at(static_cast<std::size_t>(i)); }

  // Inserts into every level (see TsdfRangeInserter3d::insert for the spans), the finest only the beams
  // within finest_max_range_m. The returned beam counts are those of the coarsest level (all beams).
  TsdfInsertionStats insert(const TsdfRangeInserter3d& inserter, std::span<const Eigen::Vector3d> ends_in_map,
                            std::span<const Eigen::Vector3d> origins_in_map, std::span<const Eigen::Vector3d> normals_in_map);

  // The finest level with a valid interpolation at the point that is not saturated at its truncation
  // value (carved free space has no gradient); the coarsest level answers even when saturated;
  // nullopt if no level is valid.
  std::optional<MultiResolutionSample3d> interpolate(const Eigen::Vector3d& point_in_map) const;

  std::size_t memory_bytes() const;

  // A deep copy of levels first_level .. level_count() - 1 (its level 0 is this map's first_level):
  // the coarse part a loop-closure search keeps of a finished submap. Throws std::out_of_range for a
  // level outside [0, level_count()). The copy has no range limit.
  MultiResolutionTsdf3d copy_of_levels(int first_level) const;

 private:
  MultiResolutionTsdf3d() = default;
  TsdfInsertionStats insert_near_beams(const TsdfRangeInserter3d& inserter, std::span<const Eigen::Vector3d> ends,
                                       std::span<const Eigen::Vector3d> origins,
                                       std::span<const Eigen::Vector3d> normals, TsdfGrid3d& grid);

  std::vector<TsdfGrid3d> levels_;
  double finest_max_range_m_ = 0.0;
  // Scratch for the beams of the finest level (reused across insertions).
  std::vector<Eigen::Vector3d> near_ends_;
  std::vector<Eigen::Vector3d> near_origins_;
  std::vector<Eigen::Vector3d> near_normals_;
};

}  // namespace cairn::mapping
