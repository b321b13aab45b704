#include "cairn/mapping/probability3d/probability_range_inserter_3d.h"

#include <stdexcept>

namespace cairn::mapping {

ProbabilityRangeInserter3d::ProbabilityRangeInserter3d(const ProbabilityRangeInserter3dOptions& options)
    : options_(options) {
  if (!(options.hit_probability > 0.5F && options.hit_probability < 1.0F) ||
      !(options.miss_probability > 0.0F && options.miss_probability < 0.5F) || options.free_space_voxels < 0) {
    throw std::invalid_argument(
        "ProbabilityRangeInserter3d: hit_probability in (0.5, 1), miss_probability in (0, 0.5) and "
        "free_space_voxels >= 0 needed");
  }
}

void ProbabilityRangeInserter3d::insert(std::span<const Eigen::Vector3d> ends, std::span<const Eigen::Vector3d> origins,
                                        std::uint32_t insertion, ProbabilityGrid3d& grid) const {
  if (ends.empty()) return;
  if (origins.empty() || (origins.size() != 1 && origins.size() != ends.size())) {
    throw std::invalid_argument("ProbabilityRangeInserter3d::insert: one origin, or one per end point");
  }
  const auto origin_of = [&](std::size_t i) -> const Eigen::Vector3d& { return origins[origins.size() == 1 ? 0 : i]; };
  for (const Eigen::Vector3d& end : ends) {
    if (end.allFinite()) grid.update(grid.voxel_index(end), options_.hit_probability, insertion);
  }
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (!ends[i].allFinite() || !origin_of(i).allFinite()) continue;
    const Eigen::Vector3i origin_cell = grid.voxel_index(origin_of(i));
    const Eigen::Vector3i delta = grid.voxel_index(ends[i]) - origin_cell;
    const int samples = delta.cwiseAbs().maxCoeff();
    for (int k = std::max(0, samples - options_.free_space_voxels); k < samples; ++k) {
      grid.update(origin_cell + delta * k / samples, options_.miss_probability, insertion);
    }
  }
}

}  // namespace cairn::mapping
