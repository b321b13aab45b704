#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cairn::mapping {

MultiResolutionTsdf3d::MultiResolutionTsdf3d(const MultiResolutionTsdf3dOptions& options) {
  if (options.levels < 1 || !(options.finest_resolution_m > 0.0) || !(options.relative_truncation > 0.0) ||
      (options.levels > 1 && !(options.level_scale > 1.0)) || !(options.finest_max_range_m >= 0.0)) {
    throw std::invalid_argument(
        "MultiResolutionTsdf3d: need levels >= 1, finest_resolution_m > 0, relative_truncation > 0, "
        "level_scale > 1 when levels > 1 and finest_max_range_m >= 0");
  }
  if (options.levels > 1) finest_max_range_m_ = options.finest_max_range_m;
  double resolution = options.finest_resolution_m;
  levels_.reserve(static_cast<std::size_t>(options.levels));
  for (int i = 0; i < options.levels; ++i) {
    levels_.emplace_back(TsdfGrid3dOptions{resolution, options.relative_truncation * resolution});
    resolution *= options.level_scale;
  }
}

TsdfInsertionStats MultiResolutionTsdf3d::insert(const TsdfRangeInserter3d& inserter, std::span<const Eigen::Vector3d> ends,
                                                 std::span<const Eigen::Vector3d> origins,
                                                 std::span<const Eigen::Vector3d> normals) {
  TsdfInsertionStats total;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    TsdfGrid3d& grid = levels_[i];
    const TsdfInsertionStats s = i == 0 && finest_max_range_m_ > 0.0
                                     ? insert_near_beams(inserter, ends, origins, normals, grid)
                                     : inserter.insert(ends, origins, normals, grid);
    total.beams = s.beams;
    total.euclidean_beams = s.euclidean_beams;
    total.voxel_updates += s.voxel_updates;
  }
  return total;
}

TsdfInsertionStats MultiResolutionTsdf3d::insert_near_beams(const TsdfRangeInserter3d& inserter,
                                                            std::span<const Eigen::Vector3d> ends,
                                                            std::span<const Eigen::Vector3d> origins,
                                                            std::span<const Eigen::Vector3d> normals, TsdfGrid3d& grid) {
  // Same span-size rules as the inserter; a mismatch is left for it to report.
  if ((origins.size() != 1 && origins.size() != ends.size()) || (!normals.empty() && normals.size() != ends.size())) {
    return inserter.insert(ends, origins, normals, grid);
  }
  const double max_squared = finest_max_range_m_ * finest_max_range_m_;
  near_ends_.clear();
  near_origins_.clear();
  near_normals_.clear();
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const Eigen::Vector3d& origin = origins.size() == 1 ? origins[0] : origins[i];
    if (!((ends[i] - origin).squaredNorm() <= max_squared)) continue;  // also drops non-finite ends
    near_ends_.push_back(ends[i]);
    if (origins.size() != 1) near_origins_.push_back(origin);
    if (!normals.empty()) near_normals_.push_back(normals[i]);
  }
  if (origins.size() == 1) near_origins_.push_back(origins[0]);
  return inserter.insert(near_ends_, near_origins_, near_normals_, grid);
}

std::optional<MultiResolutionSample3d> MultiResolutionTsdf3d::interpolate(const Eigen::Vector3d& p) const {
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    const auto s = levels_[i].interpolate(p);
    if (!s) continue;
    // Saturated (all corners at the truncation value, e.g. carved free space): no gradient here, so a
    // coarser level with the point inside its band is more useful. The coarsest answers regardless.
    const bool saturated = std::abs(s->sdf_m) >= 0.999 * levels_[i].truncation_distance_m();
    if (!saturated || i + 1 == levels_.size()) return MultiResolutionSample3d{*s, static_cast<int>(i)};
  }
  return std::nullopt;
}

MultiResolutionTsdf3d MultiResolutionTsdf3d::copy_of_levels(int first_level) const {
  if (first_level < 0 || first_level >= level_count()) {
    throw std::out_of_range("MultiResolutionTsdf3d::copy_of_levels: no level " + std::to_string(first_level));
  }
  MultiResolutionTsdf3d copy;
  copy.levels_.reserve(levels_.size() - static_cast<std::size_t>(first_level));
  for (std::size_t i = static_cast<std::size_t>(first_level); i < levels_.size(); ++i) {
    copy.levels_.push_back(levels_[i].clone());
  }
  return copy;
}

std::size_t MultiResolutionTsdf3d::memory_bytes() const {
  std::size_t n = 0;
  for (const TsdfGrid3d& grid : levels_) n += grid.memory_bytes();
  return n;
}

}  // namespace cairn::mapping
