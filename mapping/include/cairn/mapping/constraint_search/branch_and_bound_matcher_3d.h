#pragma once
// Branch-and-bound scan-to-submap matching on a 3D TSDF for loop-closure constraints (thesis 5.6.2,
// eqs. 5.17-5.22), the 3D counterpart of BranchAndBoundMatcher2d.
//
// Search space: roll and pitch of the initial estimate are kept (gravity is known from the IMU), so
// rotations are yaw offsets k * step about the submap z axis, applied around the sensor position
// (R = R_z(k * step) * R_initial; the scan is rotated once per angle), times integer voxel shifts
// (dx, dy, dz) of the translation on level options.map_level of the multi-resolution TSDF. A leaf's
// score is the mean over the K scan points of min(|Phi_N|, tau), Phi_N the TSDF read at the point's
// voxel (nearest neighbour, no interpolation), unknown voxels counting tau; lower is better (eq. 5.17
// divided by K). A node at height h covers 2^h x 2^h x 2^h shifts of one rotation (eight children);
// its bound (eq. 5.22 over K) reads the precomputed MinAbsTsdfPyramid3d and is never above any leaf
// score below it. Nodes are visited depth first, children in order of their bound; a node is pruned
// when its bound is not below the best leaf so far (or, with prune_with_acceptance_threshold, above
// max_mean_abs_tsdf_m).
//
// The best leaf is accepted (eq. 5.18) if its score <= max_mean_abs_tsdf_m and at least
// min_overlap_fraction of the points fall on known voxels; an accepted match is then refined with the
// continuous TsdfScanMatcher3d on the whole multi-resolution map, and the refined pose is reported
// unless refinement failed or moved further than one truncation distance (of the searched level) or
// two angular steps (then the discrete pose is kept).
// Optional verification (max_verified_rms_m > 0): the nearest-voxel score on a coarse level cannot tell
// a right revisit with little overlap from a wrong pose that grazes many surfaces, so an accepted match
// is re-scored at its final pose with the interpolated TSDF (the finest valid level of the whole map):
// the RMS of the signed distance over the points where the map is valid, and the share of such points.
// It stays accepted only if that RMS <= max_verified_rms_m and the share >= min_verified_fraction.
//
// Frames: the submap's TSDF is in frame "submap"; T_submap_sensor places the sensor in it.
// The matcher keeps a reference to the map: the map must outlive it and must not be written to while
// it exists. match*() are const and thread-safe (all search state is local).

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_3d.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_scan_matcher_3d.h"

namespace cairn::mapping {

struct BranchAndBoundMatcher3dOptions {
  int map_level = 0;                        // level of the MultiResolutionTsdf3d searched (0 = finest)
  double linear_search_window_xy_m = 3.0;   // half-width of the translation window in x and y
  double linear_search_window_z_m = 0.5;    // half-width of the translation window in z
  double angular_search_window_deg = 20.0;  // half-width of the yaw window (about the submap z axis)
  double angular_step_deg = 0.0;            // 0 = acos(1 - r^2 / (2 d_max^2)), d_max the farthest
                                            // point's horizontal range, r the level's voxel size
  int depth = 5;                            // number of precomputed heights (0 .. depth - 1)
  double max_mean_abs_tsdf_m = 0.05;        // acceptance threshold on the score (eq. 5.18)
  double min_overlap_fraction = 0.3;        // acceptance: share of points on known voxels at the best leaf
  bool prune_with_acceptance_threshold = true;  // prune nodes whose bound exceeds max_mean_abs_tsdf_m
                                                // (faster; when no leaf is below it, score is +inf)
  bool refine = true;                       // refine an accepted match with TsdfScanMatcher3d
  double max_verified_rms_m = 0.0;          // verification of an accepted match; 0 = off
  double min_verified_fraction = 0.0;       // verification: share of points where the map is valid
  TsdfScanMatcher3dOptions refinement;      // options of that refinement
};

struct BranchAndBoundMatch3d {
  Rigid3d T_submap_sensor;           // refined pose if refinement succeeded, else the discrete one
  Rigid3d T_submap_sensor_discrete;  // best leaf of the search
  double score = 0.0;                // mean min(|TSDF|, tau) at the best leaf, metres, lower is better
  double overlap_fraction = 0.0;     // share of points on known voxels at the best leaf
  bool accepted = false;             // score and overlap pass the thresholds
  bool refined = false;              // T_submap_sensor comes from the continuous refinement
  bool verified = false;             // verification ran (it may have rejected the match)
  double verified_rms_m = 0.0;       // RMS interpolated TSDF at T_submap_sensor over the valid points
  double verified_fraction = 0.0;    // share of points where the map is valid at T_submap_sensor
  double angular_step_rad = 0.0;     // yaw step that was searched
  std::size_t nodes_visited = 0;     // tree nodes whose bound or score was evaluated (leaves included)
  std::size_t leaves_evaluated = 0;  // height-0 scores evaluated
};

class BranchAndBoundMatcher3d {
 public:
  // Precomputes the pyramid from map.level(options.map_level). Keeps a reference to `map` (it must
  // outlive the matcher and not be written to). Throws std::invalid_argument for bad options
  // (map_level outside the map's levels, negative windows, non-positive threshold, depth outside [1, 12],
  // fractions outside [0, 1], negative step or verification RMS) or a level without known voxels.
  BranchAndBoundMatcher3d(const MultiResolutionTsdf3d& map, const BranchAndBoundMatcher3dOptions& options);

  // Window of the options around the estimate. Error if no finite point is given.
  Result<BranchAndBoundMatch3d> match(std::span<const Eigen::Vector3d> points_in_sensor,
                                      const Rigid3d& initial_T_submap_sensor) const;
  // Same with an explicit window (half-widths; a caller that trusts its seed more searches less).
  Result<BranchAndBoundMatch3d> match(std::span<const Eigen::Vector3d> points_in_sensor,
                                      const Rigid3d& initial_T_submap_sensor, double linear_search_window_xy_m,
                                      double linear_search_window_z_m, double angular_search_window_deg) const;
  // match()'s window with every leaf scored and no pruning: the reference for tests and benchmarks.
  Result<BranchAndBoundMatch3d> match_exhaustive(std::span<const Eigen::Vector3d> points_in_sensor,
                                                 const Rigid3d& initial_T_submap_sensor) const;

  const MinAbsTsdfPyramid3d& pyramid() const { return pyramid_; }
  const BranchAndBoundMatcher3dOptions& options() const { return options_; }
  std::size_t memory_bytes() const { return pyramid_.memory_bytes(); }  // pyramid storage

 private:
  struct Window;
  Result<BranchAndBoundMatch3d> search(std::span<const Eigen::Vector3d> points, const Window& window,
                                       bool exhaustive) const;
  void finish(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& match, double step_rad) const;
  void refine(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& match, double step_rad) const;
  void verify(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& match) const;

  const MultiResolutionTsdf3d& map_;
  BranchAndBoundMatcher3dOptions options_;
  MinAbsTsdfPyramid3d pyramid_;
  TsdfScanMatcher3d refiner_;
};

}  // namespace cairn::mapping
