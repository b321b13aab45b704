#pragma once
// Options of the 2D SLAM pipeline and their strict YAML form (config/slam2d/*.yaml, keys and units in
// config/README.md). Every key is optional (defaults below); unknown keys, wrong types and values out
// of range throw ConfigError with file:line (cairn/core/config_reader.h).

#include <cstddef>
#include <filesystem>

#include "cairn/core/config_reader.h"
#include "cairn/mapping/slam2d/local_slam_2d.h"

namespace cairn::mapping {

// Standard deviations of the pose-graph constraints (information = diag(1/sigma^2)).
struct PoseGraphWeights2dOptions {
  double local_translation_sigma_m = 0.02;
  double local_rotation_sigma_deg = 0.5;
  double odometry_translation_sigma_m = 0.1;  // per odometry constraint between consecutive scan nodes
  double odometry_rotation_sigma_deg = 2.0;
  double loop_translation_sigma_m = 0.05;
  double loop_rotation_sigma_deg = 1.0;
};

struct LoopClosure2dOptions {
  bool enabled = true;
  double search_radius_m = 10.0;          // submaps whose origins are this close to the scan are searched
  std::size_t scan_stride = 3;            // every n-th scan node of a finished submap is searched
  std::size_t min_submap_separation = 2;  // skip submaps this close in creation order (they overlap anyway)
  // At most this many target submaps per finished submap, nearest first (0 = every one in the radius):
  // bounds the searches per finished submap, so their total grows linearly with the submap count.
  std::size_t max_candidate_submaps = 0;
  // Accepted matches after which a job stops searching further scans against the same target
  // (0 = search every chosen scan): more closures between one pair add little information.
  std::size_t max_matches_per_submap_pair = 0;
  // Solve points: the first finished submap after this many new scan nodes since the last one (0 =
  // every finished submap); closures found meanwhile wait for it. finish() always optimises last.
  std::size_t optimize_every_n_nodes = 0;
  // Narrow window for connected pairs: a target submap that already holds an accepted closure from a
  // scan node at most connected_lookback_nodes older than the finished submap's first node is
  // searched with these half-widths instead (its seed is already good); 0 = the full window.
  double connected_linear_search_window_m = 0.0;
  double connected_angular_search_window_deg = 0.0;
  std::size_t connected_lookback_nodes = 100;
  // Branch-and-bound matchers (their pyramids) kept for reuse across finished submaps (LRU).
  std::size_t max_cached_matchers = 32;
  // Branch and bound (see constraint_search/branch_and_bound_matcher_2d.h):
  double linear_search_window_m = 2.0;
  double angular_search_window_deg = 15.0;
  double angular_step_deg = 0.0;          // 0 = from the scan's extent
  int depth = 6;
  double max_mean_abs_tsdf_m = 0.05;      // acceptance threshold, eq. 5.18 per point
  double min_overlap_fraction = 0.4;
  double max_refined_mean_abs_tsdf_m = 0.04;  // after the continuous refinement on the fine grid
  // Windows that grow with the seed's uncertainty (0 growth = off): a pair is searched with
  // half-widths min_*_search_window + growth * L, capped at the full (linear/angular_search_window)
  // ones, where L is the shortest path length from the finished submap to the target through
  // consecutive submaps (distance travelled) and submaps already joined by loop closures (length 0).
  // Branch and bound takes the best score in its window however far from the seed, so a window much
  // wider than the seed's error trades a correct match for an alias (parallel corridors a few metres
  // apart) even when the trajectory between the two places is short or already closed.
  double min_linear_search_window_m = 1.0;
  double min_angular_search_window_deg = 10.0;
  double window_growth_per_m = 0.0;              // metres of window per metre of path
  double angular_window_growth_deg_per_m = 0.0;  // degrees of window per metre of path
  double huber_scale = 1.0;               // Huber loss on loop-closure residuals (whitened units)
  int optimizer_iterations = 30;
  std::size_t threads = 1;                // constraint-search workers
  bool deterministic = true;              // wait for jobs and optimise at each solve point (reproducible)
};

// kMapping builds the map; kLocalization tracks the sensor in a loaded map (Slam2d::from_state /
// load) without changing it (set by the caller, e.g. `cairn map --localize`, not by the YAML file).
enum class Slam2dMode { kMapping, kLocalization };

struct Localization2dOptions {
  // A scan is localised when the mean min(|Phi|, tau) of its points on the fine grid of the best
  // loaded submap is at most this (after the continuous match); otherwise branch and bound
  // relocalises it (window of loop_closure.*_search_window_* around the prediction, or every loaded
  // submap's full extent while the pose is unknown).
  double max_mean_abs_tsdf_m = 0.05;
  // Branch-and-bound acceptance of relocalisation on the coarse grid (discrete cells, so looser than
  // the loop closures'); the refined pose must then pass loop_closure.max_refined_mean_abs_tsdf_m.
  double relocalization_max_mean_abs_tsdf_m = 0.1;
  std::size_t candidate_submaps = 3;  // nearest loaded submaps tried per scan
};

struct Slam2dOptions {
  LocalSlam2dOptions local;
  PoseGraphWeights2dOptions weights;
  LoopClosure2dOptions loop_closure;
  Slam2dMode mode = Slam2dMode::kMapping;
  Localization2dOptions localization;
};

// Reads the keys of `map` (the top level of a slam2d file) and calls map.finish().
Slam2dOptions read_slam2d_options(ConfigMap& map);
Slam2dOptions load_slam2d_options(const std::filesystem::path& path);

}  // namespace cairn::mapping
