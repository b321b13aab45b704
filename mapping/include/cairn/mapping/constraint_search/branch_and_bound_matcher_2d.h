#pragma once
// Branch-and-bound scan-to-submap matching on a 2D TSDF for loop-closure constraints (thesis 5.6.2,
// after Cartographer's fast correlative matcher, with the TSDF bound of eqs. 5.19-5.22).
//
// Search space: rotations theta_0 + k * step (one per angle; the scan is rotated once per angle)
// times integer cell shifts (dx, dy) of the translation. A leaf's score is the mean over the K scan
// points of min(|Phi_N|, tau), Phi_N the TSDF read at the point's cell (no interpolation), unknown
// cells counting tau; lower is better (eq. 5.17 divided by K). A node at height h covers 2^h x 2^h
// shifts of one rotation; its bound (eq. 5.22 over K) reads the precomputed pyramid and is never
// above any leaf score below it. Nodes are visited depth first, children in order of their bound;
// a node is pruned when its bound is not below the best leaf so far (or, with
// prune_with_acceptance_threshold, above max_mean_abs_tsdf_m).
//
// The best leaf is accepted (eq. 5.18) if its score <= max_mean_abs_tsdf_m and at least
// min_overlap_fraction of the points fall on known cells; an accepted match is then refined with the
// continuous TsdfScanMatcher2d, and the refined pose is reported unless refinement failed or moved
// further than one truncation distance / two angular steps (then the discrete pose is kept).
//
// Frames: the submap's TSDF is in frame "submap"; T_submap_sensor places the sensor in it.
// The matcher keeps a reference to the grid: the grid must outlive it and must not be written to
// while it exists. match*() are const and thread-safe (all search state is local).

#include <cstddef>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_scan_matcher_2d.h"

namespace cairn::mapping {

struct BranchAndBoundMatcher2dOptions {
  double linear_search_window_m = 3.0;     // half-width of the translation window of match()
  double angular_search_window_deg = 30.0; // half-width of the rotation window of match()
  double angular_step_deg = 0.0;           // 0 = acos(1 - r^2 / (2 d_max^2)): a cell at the farthest point
  int depth = 7;                           // number of precomputed heights (0 .. depth - 1)
  double max_mean_abs_tsdf_m = 0.05;       // acceptance threshold on the score (eq. 5.18)
  double min_overlap_fraction = 0.3;       // acceptance: share of points on known cells at the best leaf
  bool prune_with_acceptance_threshold = true;  // prune nodes whose bound exceeds max_mean_abs_tsdf_m
                                                // (faster; when no leaf is below it, score is +inf)
  bool refine = true;                      // refine an accepted match with TsdfScanMatcher2d
  TsdfScanMatcher2dOptions refinement;     // options of that refinement
  double submap_probe_half_extent_m = 100.0;  // known cells are looked for within this of the submap
                                              // origin (see known_cell_bounds) by the 2-argument constructor
};

struct BranchAndBoundMatch2d {
  Rigid2d T_submap_sensor;           // refined pose if refinement succeeded, else the discrete one
  Rigid2d T_submap_sensor_discrete;  // best leaf of the search
  double score = 0.0;                // mean min(|TSDF|, tau) at the best leaf, metres, lower is better
  double overlap_fraction = 0.0;     // share of points on known cells at the best leaf
  bool accepted = false;             // score and overlap pass the thresholds
  bool refined = false;              // T_submap_sensor comes from the continuous refinement
  double angular_step_rad = 0.0;     // rotation step that was searched
  std::size_t nodes_visited = 0;     // tree nodes whose bound or score was evaluated (leaves included)
  std::size_t leaves_evaluated = 0;  // height-0 scores evaluated
};

class BranchAndBoundMatcher2d {
 public:
  // Precomputes the pyramid over the submap's known cells (found with known_cell_bounds).
  // Throws std::invalid_argument for bad options (non-positive windows or threshold, depth outside
  // [1, 16], fraction outside [0, 1], negative step) or a submap without known cells.
  BranchAndBoundMatcher2d(const TsdfGrid2d& submap, const BranchAndBoundMatcher2dOptions& options);
  // Same over an explicit box of cells (for callers that track the submap's extent).
  BranchAndBoundMatcher2d(const TsdfGrid2d& submap, const CellBox2d& known_cells,
                          const BranchAndBoundMatcher2dOptions& options);

  // Window of +-linear_search_window_m, +-angular_search_window_deg around the estimate.
  // Error if no finite point is given.
  Result<BranchAndBoundMatch2d> match(std::span<const Eigen::Vector2d> points_in_sensor,
                                      const Rigid2d& initial_T_submap_sensor) const;
  // Same with an explicit window (half-widths; a caller that trusts its seed more searches less).
  Result<BranchAndBoundMatch2d> match(std::span<const Eigen::Vector2d> points_in_sensor,
                                      const Rigid2d& initial_T_submap_sensor, double linear_search_window_m,
                                      double angular_search_window_deg) const;
  // Relocalisation: sensor positions over the whole known extent of the submap, all rotations.
  Result<BranchAndBoundMatch2d> match_full_submap(std::span<const Eigen::Vector2d> points_in_sensor) const;
  // match()'s window with every leaf scored and no pruning: the reference for tests and benchmarks.
  Result<BranchAndBoundMatch2d> match_exhaustive(std::span<const Eigen::Vector2d> points_in_sensor,
                                                 const Rigid2d& initial_T_submap_sensor) const;

  const MinAbsTsdfPyramid2d& pyramid() const { return pyramid_; }
  const BranchAndBoundMatcher2dOptions& options() const { return options_; }

 private:
  struct Window;
  Result<BranchAndBoundMatch2d> search(std::span<const Eigen::Vector2d> points, const Window& window,
                                       bool exhaustive) const;
  void finish(std::span<const Eigen::Vector2d> points, BranchAndBoundMatch2d& match, double step_rad) const;

  const TsdfGrid2d& grid_;
  BranchAndBoundMatcher2dOptions options_;
  MinAbsTsdfPyramid2d pyramid_;
  TsdfScanMatcher2d refiner_;
};

}  // namespace cairn::mapping
