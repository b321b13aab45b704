#pragma once
// Range-data update of a 3D TSDF (thesis 5.5.2). For a beam from origin o to end point h:
//  * projective update (eq. 5.7-5.9): every voxel c crossed by the ray up to tau behind h receives
//        d = |h - o| - (c_centre - o) . dir        (positive between sensor and surface)
//  * approximate Euclidean update (eq. 5.11): the voxels along the scan normal n through h (n turned
//    towards the sensor), s in [-tau, tau], receive the point-to-plane distance d = (c_centre - h) . n;
//    free space in front of the band is still carved along the ray (projective, truncated to tau).
//    A beam without a usable normal (NaN, or grazing: |n . dir| below min_normal_cosine) falls back to
//    the projective update.
// d is truncated to [-tau, tau] (eq. 5.6) and merged by the weighted mean of eq. 5.8-5.9. The weight is
// constant by default (the thesis found no gain from eq. 5.10 in 3D); eq. 5.10 is available.
// Free-space voxels further than max_free_space_m in front of the surface are not touched.

#include <span>

#include <Eigen/Core>

#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"

namespace cairn::mapping {

enum class TsdfUpdateRule { kProjective, kApproximateEuclidean };
enum class TsdfWeightFunction { kConstant, kExponential };

struct TsdfRangeInserter3dOptions {
  TsdfUpdateRule update_rule = TsdfUpdateRule::kProjective;
  TsdfWeightFunction weight_function = TsdfWeightFunction::kConstant;
  double free_space_weight = 1.0;      // w_free of eq. 5.10 for voxels beyond tau in front; 0 = no carving
  double epsilon_m = 0.05;             // eq. 5.10 (exponential only)
  double sigma_per_m2 = 100.0;         // eq. 5.10 (exponential only)
  double max_free_space_m = 2.0;       // carving reaches this far in front of the surface
  double max_weight = 1000.0;          // accumulated weight cap (lets a map keep adapting)
  double min_normal_cosine = 0.1;      // Euclidean: |n . dir| below this → projective for that beam
};

struct TsdfInsertionStats {
  std::size_t beams = 0;
  std::size_t euclidean_beams = 0;     // beams updated along their normal
  std::size_t voxel_updates = 0;
};

class TsdfRangeInserter3d {
 public:
  // Throws std::invalid_argument for negative weights/distances or max_weight <= 0.
  explicit TsdfRangeInserter3d(const TsdfRangeInserter3dOptions& options);

  // Inserts beams ending at `ends_in_map`. `origins_in_map` holds one origin for all beams or one per
  // beam (motion-compensated sweeps have a sensor origin per point). `normals_in_map` is empty or one
  // per beam (NaN where unknown); it is only used by the Euclidean rule. Non-finite ends are skipped.
  // Throws std::invalid_argument when the span sizes do not match.
  TsdfInsertionStats insert(std::span<const Eigen::Vector3d> ends_in_map, std::span<const Eigen::Vector3d> origins_in_map,
                            std::span<const Eigen::Vector3d> normals_in_map, TsdfGrid3d& grid) const;

  double weight(double d_m, double truncation_distance_m) const;

 private:
  void update_voxel(TsdfGrid3d::CachedWriter& writer, double tau, const Eigen::Vector3i& index, double d_m,
                    TsdfInsertionStats& stats) const;
  void projective_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& end, double min_d_m, TsdfGrid3d& grid,
                      TsdfGrid3d::CachedWriter& writer, TsdfInsertionStats& stats) const;
  void euclidean_band(const Eigen::Vector3d& end, const Eigen::Vector3d& normal, const TsdfGrid3d& grid,
                      TsdfGrid3d::CachedWriter& writer, TsdfInsertionStats& stats) const;

  TsdfRangeInserter3dOptions options_;
};

}  // namespace cairn::mapping
