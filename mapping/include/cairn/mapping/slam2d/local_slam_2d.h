#pragma once
// Local 2D SLAM (thesis 5.5 in 2D, Cartographer-style local trajectory builder): every scan is
// registered against the older of the two active submaps, seeded by the odometry pose change since the
// previous scan (never by velocity extrapolation: the benchmark logs have scans 1 m and tens of degrees
// apart), in three steps:
//   1. a small exhaustive search over rotations (and optionally translations) around the seed on the
//      coarse grid, scoring sum min(|Phi|, tau) with unknown cells at tau (covers the odometry's
//      rotational uncertainty);
//   2. TsdfScanMatcher2d (Levenberg-Marquardt) on the coarse grid;
//   3. the same on the fine grid;
//   4. escalation (wide_rotation_search_window_deg > 0): if the result fits poorly (mean
//      min(|Phi|, tau) on the coarse grid above wide_search_min_fit_fraction x tau, or no match), steps
//      1-3 again over the wide rotation window, kept only when that fit is below
//      wide_search_max_fit_ratio x the narrow one (odometry whose rotation is far off: in-place turns).
// A match that moves farther from the seed than max_correction_* is rejected (the seed is kept).
// A motion filter decides whether the scan is inserted into the active submaps (and becomes a pose
// graph node): only after the pose moved max_distance_m or turned max_angle_deg, or after max_time_s.
// The local frame is never corrected: the global layer (Slam2d) keeps T_global_local.
// Not thread-safe; finished submaps are immutable and may be read from other threads.

#include <cstddef>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/laser_scan_2d.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/slam2d/submap_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_scan_matcher_2d.h"

namespace cairn::mapping {

struct MotionFilter2dOptions {
  double max_distance_m = 0.2;
  double max_angle_deg = 5.0;
  double max_time_s = 5.0;
};

struct LocalSlam2dOptions {
  Submap2dOptions submaps;
  float min_range_m = 0.1F;             // beams outside [min, max) are dropped
  float max_range_m = 30.0F;
  double voxel_filter_m = 0.05;         // matching points: one per cell of this size (0 = all)
  double rotation_search_window_deg = 3.0;
  double rotation_search_step_deg = 1.0;
  double translation_search_window_m = 0.0;  // +- in x and y, step = coarse resolution
  TsdfScanMatcher2dOptions coarse_matcher;
  TsdfScanMatcher2dOptions fine_matcher;
  double max_correction_m = 0.5;
  double max_correction_deg = 10.0;
  // Escalation: when the narrow match fits poorly (mean min(|Phi|, tau) on the coarse grid above this
  // fraction of tau, or no match), the search is repeated over +- this window; the wider result is
  // kept only if its fit is below wide_search_max_fit_ratio x the narrow one (clearly better: in a
  // corridor a far rotation can fit about as well). 0 (or not above rotation_search_window_deg) = off.
  double wide_rotation_search_window_deg = 0.0;
  double wide_search_min_fit_fraction = 0.3;
  double wide_search_max_fit_ratio = 0.85;
  double wide_translation_search_window_m = 0.0;  // +- of the wide search (at least translation_search_window_m), step 2 coarse cells
  MotionFilter2dOptions motion_filter;
};

struct SubmapInsertion2d {
  std::size_t submap = 0;       // index into LocalSlam2d::submaps()
  Rigid2d T_submap_sensor;
};

struct LocalScanResult2d {
  Rigid2d T_local_sensor;
  bool matched = false;          // registration succeeded and was accepted
  bool inserted = false;         // passed the motion filter and went into the active submaps
  std::vector<Eigen::Vector2d> points_in_sensor;  // the filtered matching points
  std::vector<SubmapInsertion2d> insertions;      // when inserted
  std::vector<std::size_t> finished_submaps;      // submaps that finished with this scan
};

// Everything of LocalSlam2d but its submaps and timers, for saving and restoring (Slam2d state file).
struct LocalSlam2dState {
  std::vector<std::size_t> active_submaps;  // oldest first
  std::optional<Rigid2d> last_odometry;
  Rigid2d last_T_local_sensor;
  std::optional<Rigid2d> last_inserted_pose;
  Time last_inserted_stamp;
  std::size_t scans = 0;
  std::size_t matched_scans = 0;
};

class LocalSlam2d {
 public:
  // Throws std::invalid_argument for inconsistent options (via the submap and matcher constructors).
  explicit LocalSlam2d(const LocalSlam2dOptions& options);

  LocalScanResult2d add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose);

  const std::vector<std::unique_ptr<Submap2d>>& submaps() const { return submaps_; }
  std::size_t scans() const { return scans_; }
  std::size_t matched_scans() const { return matched_; }
  // Wall time summed over add_scan(): filtering + matching, and TSDF insertion.
  double matching_time_s() const { return matching_time_s_; }
  double insertion_time_s() const { return insertion_time_s_; }

  LocalSlam2dState export_state() const;
  // Replaces the whole state; the caller validated that active indices lie inside `submaps`.
  void restore(const LocalSlam2dState& state, std::vector<std::unique_ptr<Submap2d>> submaps);

  // The valid beams of a scan within the range limits, and their voxel-filtered subset.
  static std::vector<Eigen::Vector2d> valid_points(const LaserScan2d& scan, float min_range_m, float max_range_m);
  static std::vector<Eigen::Vector2d> voxel_filter(const std::vector<Eigen::Vector2d>& points, double cell_m);
  // Mean min(|Phi|, tau) of the points at T_map_sensor, unknown cells at tau (tau for no point).
  static double fit_m(const TsdfGrid2d& grid, const std::vector<Eigen::Vector2d>& points, const Rigid2d& T_map_sensor);
  // Scans given the wider rotation search, and those where its result was kept (this object's, not
  // saved in the state).
  std::size_t wide_searches() const { return wide_searches_; }
  std::size_t wide_searches_adopted() const { return wide_adopted_; }

 private:
  Rigid2d register_scan(const Submap2d& submap, const std::vector<Eigen::Vector2d>& points, const Rigid2d& seed,
                        bool& matched);
  // Rotation search over +- window_deg, then coarse and fine refinement; nullopt when a refinement
  // fails or the correction exceeds the limits (max_correction_deg grows with the window).
  std::optional<Rigid2d> match_in_window(const Submap2d& submap, const std::vector<Eigen::Vector2d>& points,
                                         const Rigid2d& seed, double window_deg, double translation_window_m) const;
  Rigid2d search_rotation(const TsdfGrid2d& grid, const std::vector<Eigen::Vector2d>& points, const Rigid2d& seed,
                          double window_deg, double translation_window_m) const;

  LocalSlam2dOptions options_;
  TsdfScanMatcher2d coarse_matcher_;
  TsdfScanMatcher2d fine_matcher_;
  std::vector<std::unique_ptr<Submap2d>> submaps_;
  std::vector<std::size_t> active_;  // indices of the active submaps, oldest first
  std::optional<Rigid2d> last_odometry_;
  Rigid2d last_T_local_sensor_;
  std::optional<Rigid2d> last_inserted_pose_;
  Time last_inserted_stamp_;
  std::size_t scans_ = 0;
  std::size_t matched_ = 0;
  std::size_t wide_searches_ = 0;
  std::size_t wide_adopted_ = 0;
  double matching_time_s_ = 0.0;
  double insertion_time_s_ = 0.0;
};

}  // namespace cairn::mapping
