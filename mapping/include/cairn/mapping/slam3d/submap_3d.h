#pragma once
// A 3D submap (thesis 5.6, after Cartographer): a locally consistent multi-resolution TSDF built from
// a fixed number of consecutive sweeps, stored in the submap frame (origin at T_local_submap) so that
// moving the submap in the pose graph never requires re-insertion. After `insertions_per_submap`
// insertions it is finished and immutable, so constraint-search workers read it without a lock.
// Not thread-safe while it is being written.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/mapping/probability3d/probability_range_inserter_3d.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"

namespace cairn::mapping {

struct Submap3dOptions {
  MultiResolutionTsdf3dOptions map;
  TsdfRangeInserter3dOptions inserter;
  std::size_t insertions_per_submap = 40;
  // Also keep occupancy probability grids at the TSDF's resolutions (the matching ablation: the
  // odometry registers against them instead; everything else still uses the TSDF).
  bool probability_grids = false;
  ProbabilityRangeInserter3dOptions probability_inserter;
};

class Submap3d {
 public:
  // Throws std::invalid_argument for 0 insertions or invalid map/inserter options.
  Submap3d(const Rigid3d& T_local_submap, const Submap3dOptions& options);

  const Rigid3d& T_local_submap() const { return T_local_submap_; }
  const MultiResolutionTsdf3d& map() const { return map_; }
  // The probability grids, finest first (one per TSDF level); empty unless probability_grids.
  std::span<const ProbabilityGrid3d> probability_grids() const { return probability_; }
  std::size_t insertion_count() const { return insertions_; }
  bool finished() const { return insertions_ >= insertions_per_submap_; }

  // Inserts a sweep given in the local (odometry) frame: end points, one origin or one per point, and
  // optional normals (see TsdfRangeInserter3d::insert). Returns false (and inserts nothing) once
  // finished.
  bool insert(std::span<const Eigen::Vector3d> ends_in_local, std::span<const Eigen::Vector3d> origins_in_local,
              std::span<const Eigen::Vector3d> normals_in_local);

 private:
  Rigid3d T_local_submap_;
  Rigid3d T_submap_local_;
  std::size_t insertions_per_submap_;
  TsdfRangeInserter3d inserter_;
  MultiResolutionTsdf3d map_;
  ProbabilityRangeInserter3d probability_inserter_;
  std::vector<ProbabilityGrid3d> probability_;
  std::size_t insertions_ = 0;
  // Scratch buffers reused across insertions (no allocation once warm).
  std::vector<Eigen::Vector3d> ends_;
  std::vector<Eigen::Vector3d> origins_;
  std::vector<Eigen::Vector3d> normals_;
};

}  // namespace cairn::mapping
