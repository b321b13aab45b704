#pragma once
// Range data into a ProbabilityGrid3d the way Cartographer's 3D range data inserter does it: the voxel
// of each end point is observed occupied (hit_probability), then the last `free_space_voxels` voxels
// before it on the beam are observed free (miss_probability), sampled on the beam so that consecutive
// samples step one voxel along its longest axis. Defaults are Cartographer's 3D trajectory builder's.
// The TSDF ablation of issue 6 (the odometry's own maps are TSDFs, tsdf_range_inserter_3d.h).

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "cairn/mapping/probability3d/probability_grid_3d.h"

namespace cairn::mapping {

struct ProbabilityRangeInserter3dOptions {
  float hit_probability = 0.55F;   // in (0.5, 1)
  float miss_probability = 0.49F;  // in (0, 0.5)
  int free_space_voxels = 2;       // >= 0
};

class ProbabilityRangeInserter3d {
 public:
  // Throws std::invalid_argument for probabilities outside their ranges or negative free_space_voxels.
  explicit ProbabilityRangeInserter3d(const ProbabilityRangeInserter3dOptions& options = {});

  // One sweep: end points and one origin for all or one per end (as TsdfRangeInserter3d); non-finite
  // ends are skipped. `insertion` identifies the sweep (each voxel is updated once per id).
  void insert(std::span<const Eigen::Vector3d> ends, std::span<const Eigen::Vector3d> origins, std::uint32_t insertion,
              ProbabilityGrid3d& grid) const;

 private:
  ProbabilityRangeInserter3dOptions options_;
};

}  // namespace cairn::mapping
