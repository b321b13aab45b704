#pragma once
// 2D SLAM front to back (thesis 5.6 in 2D): LocalSlam2d registers every scan against the active
// submaps; scans that pass the motion filter become pose-graph scan nodes, each submap a submap node,
// with a local-match constraint from every submap to every scan inserted into it and an odometry
// constraint between consecutive scan nodes. When a submap finishes, constraint-search jobs match a
// subset of its scans (every scan_stride-th) against other finished submaps within a search radius of
// their current estimated pose, at most max_candidate_submaps of them, nearest first (branch and
// bound on the coarse grid, in a window that may grow with the path length between the pair, see
// loop_search_window_2d.h, refined by the continuous registration on the fine grid; the matchers
// are cached per target submap); accepted matches become loop-closure constraints, and the graph is
// optimised, warm-started from the current estimate, once optimize_every_n_nodes scan nodes have
// been added since the last solve. Optimised poses are fed back as the correction
// T_global_local, so every later scan is published in the corrected frame; the local frame itself is
// never moved.
//
// Deterministic mode waits for the search jobs and runs the optimisation synchronously at solve
// points (every finished submap, or with optimize_every_n_nodes the first finished submap after that
// many new scan nodes; the searches run on while the scans in between are matched), so two runs on
// the same input give the same trajectory; otherwise jobs and the optimiser run in the background
// and their results are taken at the next scan.
//
// Localisation mode (Slam2dOptions::mode, on a Slam2d made by from_state()/load()): the loaded
// submaps are frozen. Every scan is predicted from the previous localised pose and the odometry
// change, matched (coarse then fine continuous matcher) against the nearest loaded submaps and
// accepted by its mean |TSDF| (Localization2dOptions); a scan that fails, and the first scan, is
// relocalised by branch and bound against the nearest loaded submaps (window around the prediction,
// or around set_initial_pose(); the full extent of every loaded submap when the pose is unknown).
// No submap, node or constraint is added: export_state() returns the loaded map unchanged, and
// trajectory() returns the localised poses (a scan that could not be localised keeps its prediction).
// Not thread-safe: one thread calls add_scan()/finish().

#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

#include "cairn/core/laser_scan_2d.h"
#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/slam2d/local_slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"
#include "cairn/mapping/slam2d/slam_2d_state_file.h"

namespace cairn::mapping {

struct Slam2dStatistics {
  std::size_t scans = 0;
  std::size_t matched_scans = 0;         // local registration accepted
  std::size_t wide_rotation_searches = 0;  // scans whose poor narrow fit escalated to the wide rotation search
  std::size_t wide_rotation_adopted = 0;   // ... where the wide result fitted clearly better and was kept
  std::size_t scan_nodes = 0;
  std::size_t submaps = 0;
  std::size_t finished_submaps = 0;
  std::size_t search_jobs = 0;           // scan-vs-submap searches run
  std::size_t connected_search_jobs = 0; // of them with the narrow window of a connected pair
  std::size_t relocalizations = 0;       // localisation mode: scans placed by branch and bound
  std::size_t loop_closures = 0;         // accepted loop-closure constraints
  std::size_t optimizations = 0;
  std::size_t matchers_built = 0;        // branch-and-bound pyramids built (cache misses)
  double search_time_s = 0.0;            // wall time of the search jobs, summed over the jobs
  double optimization_time_s = 0.0;      // wall time of the pose-graph solves
  double local_matching_time_s = 0.0;    // local SLAM: point filtering and scan-to-submap matching
  double local_insertion_time_s = 0.0;   // local SLAM: TSDF insertion into the active submaps
};

// A submap with its current global pose, for map export.
struct SubmapView2d {
  const Submap2d* submap = nullptr;
  Rigid2d T_global_submap;
};

class Slam2d {
 public:
  // Throws std::invalid_argument for inconsistent options.
  explicit Slam2d(const Slam2dOptions& options);
  ~Slam2d();
  Slam2d(const Slam2d&) = delete;
  Slam2d& operator=(const Slam2d&) = delete;

  // Adds one scan with the odometry pose at its time (any odometry frame; only its changes are used).
  // Returns the scan's index (0, 1, ... in call order).
  std::size_t add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose);

  // Localisation mode: the guess of the first scan's global pose (otherwise searched globally).
  void set_initial_pose(const Rigid2d& T_global_sensor);

  // Waits for all search jobs, adds their constraints and runs the final optimisation.
  void finish();

  // Current global pose of every scan added, in call order, and the scans' stamps.
  std::vector<Rigid2d> trajectory() const;
  std::vector<Time> trajectory_stamps() const;
  std::vector<SubmapView2d> submaps() const;
  Slam2dStatistics statistics() const;

  // Saving and loading (file format in slam_2d_state_file.h). export_state() first waits for the
  // running search jobs (and, non-deterministic, the background optimiser, taking its result), but
  // adds nothing to the graph: in deterministic mode a run restored with from_state() continues
  // exactly like the original (same trajectory bit for bit); matcher caches are rebuilt on demand.
  Slam2dState export_state();
  // Error (never a throw) if the state's map geometry differs from `options` or its indices do not
  // fit together; options may otherwise differ from the saving run's. Throws std::invalid_argument
  // for inconsistent options, as the constructor.
  static Result<std::unique_ptr<Slam2d>> from_state(const Slam2dOptions& options, const Slam2dState& state);
  Result<void> save(const std::filesystem::path& path);
  static Result<std::unique_ptr<Slam2d>> load(const std::filesystem::path& path, const Slam2dOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::mapping
