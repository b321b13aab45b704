#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cairn/mapping/tsdf3d/voxel_ray_walk.h"

namespace cairn::mapping {

TsdfRangeInserter3d::TsdfRangeInserter3d(const TsdfRangeInserter3dOptions& options) : options_(options) {
  if (!(options.free_space_weight >= 0.0) || !(options.epsilon_m >= 0.0) || !(options.sigma_per_m2 >= 0.0) ||
      !(options.max_free_space_m >= 0.0) || !(options.max_weight > 0.0) || !(options.min_normal_cosine >= 0.0) ||
      !(options.min_normal_cosine <= 1.0)) {
    throw std::invalid_argument(
        "TsdfRangeInserter3d: free_space_weight, epsilon_m, sigma_per_m2, max_free_space_m must be >= 0, "
        "max_weight > 0 and min_normal_cosine in [0, 1]");
  }
}

double TsdfRangeInserter3d::weight(double d_m, double tau) const {
  if (d_m > tau) return options_.free_space_weight;
  if (options_.weight_function == TsdfWeightFunction::kConstant || d_m >= -options_.epsilon_m) return 1.0;
  const double behind = d_m + options_.epsilon_m;
  return std::exp(-options_.sigma_per_m2 * behind * behind);
}

void TsdfRangeInserter3d::update_voxel(TsdfGrid3d::CachedWriter& writer, double tau, const Eigen::Vector3i& index,
                                       double d_m, TsdfInsertionStats& stats) const {
  const double w = weight(d_m, tau);
  if (!(w > 0.0)) return;
  const double truncated = std::clamp(d_m, -tau, tau);
  TsdfVoxel& voxel = writer.voxel(index);
  const double total = static_cast<double>(voxel.weight) + w;
  voxel.sdf_m = static_cast<float>((static_cast<double>(voxel.weight) * voxel.sdf_m + w * truncated) / total);
  voxel.weight = static_cast<float>(std::min(total, options_.max_weight));
  ++stats.voxel_updates;
}

// Updates the voxels along the ray whose projective distance d lies in [min_d_m, free-space limit].
void TsdfRangeInserter3d::projective_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& end, double min_d_m,
                                         TsdfGrid3d& grid, TsdfGrid3d::CachedWriter& writer,
                                         TsdfInsertionStats& stats) const {
  const double range = (end - origin).norm();
  if (!(range > 0.0) || !std::isfinite(range)) return;
  const double tau = grid.truncation_distance_m();
  const Eigen::Vector3d dir = (end - origin) / range;
  const double carve = options_.free_space_weight > 0.0 ? options_.max_free_space_m : tau;
  const double t_begin = std::max(0.0, range - std::max(carve, tau));
  const double t_end = range - min_d_m;  // d = range - t >= min_d_m
  walk_voxels(origin, dir, t_begin, t_end, grid.resolution_m(), [&](const Eigen::Vector3i& index) {
    const double d = range - (grid.voxel_center(index) - origin).dot(dir);
    if (d < min_d_m) return;
    update_voxel(writer, tau, index, d, stats);
  });
}

void TsdfRangeInserter3d::euclidean_band(const Eigen::Vector3d& end, const Eigen::Vector3d& normal,
                                         const TsdfGrid3d& grid, TsdfGrid3d::CachedWriter& writer,
                                         TsdfInsertionStats& stats) const {
  const double tau = grid.truncation_distance_m();
  walk_voxels(end - tau * normal, normal, 0.0, 2.0 * tau, grid.resolution_m(), [&](const Eigen::Vector3i& index) {
    update_voxel(writer, tau, index, (grid.voxel_center(index) - end).dot(normal), stats);
  });
}

TsdfInsertionStats TsdfRangeInserter3d::insert(std::span<const Eigen::Vector3d> ends, std::span<const Eigen::Vector3d> origins,
                                               std::span<const Eigen::Vector3d> normals, TsdfGrid3d& grid) const {
  if (origins.size() != 1 && origins.size() != ends.size()) {
    throw std::invalid_argument("TsdfRangeInserter3d::insert: need one origin or one per beam");
  }
  if (!normals.empty() && normals.size() != ends.size()) {
    throw std::invalid_argument("TsdfRangeInserter3d::insert: normals must be empty or one per beam");
  }
  const bool euclidean = options_.update_rule == TsdfUpdateRule::kApproximateEuclidean && !normals.empty();
  const double tau = grid.truncation_distance_m();
  TsdfInsertionStats stats;
  TsdfGrid3d::CachedWriter writer(grid);
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const Eigen::Vector3d& end = ends[i];
    const Eigen::Vector3d& origin = origins.size() == 1 ? origins[0] : origins[i];
    if (!end.allFinite() || !origin.allFinite()) continue;
    ++stats.beams;
    if (euclidean && normals[i].allFinite()) {
      const Eigen::Vector3d dir = (end - origin).normalized();
      Eigen::Vector3d n = normals[i].normalized();
      const double cosine = n.dot(dir);
      if (std::abs(cosine) >= options_.min_normal_cosine) {
        if (cosine > 0.0) n = -n;  // towards the sensor
        euclidean_band(end, n, grid, writer, stats);
        ++stats.euclidean_beams;
        // Free space in front of the band along the ray, at the truncation value. A voxel on the ray at
        // projective distance d lies d |cos| from the local plane: start where that leaves the band.
        if (options_.free_space_weight > 0.0) {
          projective_ray(origin, end, tau / std::abs(cosine) + 0.5 * grid.resolution_m(), grid, writer, stats);
        }
        continue;
      }
    }
    projective_ray(origin, end, -tau, grid, writer, stats);
  }
  return stats;
}

}  // namespace cairn::mapping
