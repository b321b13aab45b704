#pragma once
// Global 3D SLAM back-end (thesis 5.6, after Cartographer's global SLAM): the pose graph over the
// lidar-inertial odometry's registered sweeps and submaps, loop-closure search by 3D branch and bound
// on a worker pool, and background optimisation that yields the map->odom correction.
//
// Graph: one scan node per sweep, seeded at T_world_local * T_local_base; one submap node per submap
// when it is first seen, seeded at T_world_local * T_local_submap. Local-match constraints tie every
// submap to each sweep inserted into it (T_submap_base from the local frame) and odometry constraints
// tie consecutive sweeps (T_previous_current from the local frame), both with the local weights.
//
// Searches: only finished (immutable) submaps are searched, never one the sweep was inserted into or
// one closer than min_submap_separation (in submap order) to any of those. Every search_every_nth_sweep
// new sweep is matched against the finished submaps whose origin lies within max_constraint_distance_m
// of the sweep's current global estimate (nearest first, at most max_candidate_submaps); when a submap
// finishes, sweeps_per_finished_submap of its sweeps (evenly spread) are matched the same way. A
// (sweep, submap) pair is searched at most once. The seed is the current graph estimate; branch and
// bound searches xyz and yaw around it (roll/pitch kept) and refines; an accepted match becomes a
// loop-closure constraint submap->sweep with the loop-closure weights. The branch-and-bound pyramid of
// a finished submap is built once, by the first worker that needs it, and shared by later searches;
// beyond max_cached_matchers pyramids the least recently used is dropped (and rebuilt if needed again;
// results do not depend on it). Searches run on the levels of the submap from matcher.map_level on
// (refinement included); the finer ones are dropped when the submap finishes, which bounds the memory
// of a long run.
// Results come back from the workers through a mutex-guarded list and are added on the calling
// thread, sorted by (sweep, submap) so the order never depends on thread timing.
//
// Optimisation: once optimize_every_n_sweeps sweeps were added since the last solve and new loop
// closures are waiting, the graph (warm-started from its current poses) is solved. Background mode
// copies it to a BackgroundPoseGraphOptimizer3d and takes the result at a later add_sweep(): all
// solved node poses are replaced, nodes added since the snapshot are re-seeded with the new
// correction, and T_world_local is recomputed from the newest solved sweep node (the local frame is
// never moved). add_sweep() never waits for a search or a solve.
// Lockstep mode (reproducible runs): searches still run on the pool while sweeps arrive, but at every
// solve point add_sweep() waits for all searches, adds their results and solves synchronously, so two
// runs on the same input give bit-identical poses (with pose_graph.num_threads = 1).
//
// State: export_state() (after finish()) gives the whole graph, the sweeps with their matching clouds
// and the submaps' searched levels as plain data (global_slam_3d_state_file.h): a finished submap's
// stored levels, an active one's copied from the producer's submap as it is then (kActiveStored), so
// a localisation can use the place the run ended in; save() writes it, from_state() / load() rebuild
// an object from it. In kMapping a loaded object continues: new sweeps are chained from the last
// loaded one (same local frame, e.g. the rest of the recording), and an active saved submap's map is
// only kept for export (never searched); a submap the producer passes later with exactly its
// T_local_submap is taken as that submap (and searched once it finishes), so a run saved after
// finish() and continued gives the same result as one that only called finish() there. In
// kLocalization an active saved submap with its map is searched like a finished one.
//
// Localisation (mode kLocalization, from a loaded state): the loaded map is frozen — every loaded node
// is held fixed and the constraints among them are left out of the solves — and the producer's local
// frame is a new one, placed in the map by initial_T_world_local until the first solve. New sweeps are
// scan nodes chained by odometry constraints only (inserted_into is ignored: no submap nodes are
// added); every search_every_nth_sweep-th of them is matched against the loaded finished submaps
// within max_constraint_distance_m of its estimate, accepted matches become loop closures to the
// loaded submap, and solves (background or lockstep, as in mapping) give T_world_local. When the last
// relocalization_after_rejections searches all failed to match, the next searched sweep uses the
// relocalisation window (relocalization_window_xy_m / _deg, candidates within max_constraint_distance_m
// plus that window). Search outcomes are taken in (sweep, submap) order on the calling thread, so
// lockstep localisation is as reproducible as lockstep mapping. trajectory() and trajectory_stamps()
// hold this session's sweeps only.
// Global search (thesis 5.6.2: relocalisation after the robot was lost, no prior needed): with
// unknown_initial_pose (until the first fix, no windowed search runs: its estimate means nothing), or
// once global_search_after_rejections searches in a row failed, the next searched sweep is matched
// against EVERY loaded finished submap. Each submap's window is centred on the box of the positions of
// the loaded sweeps inserted into it (in the submap frame), half-widths that box's half-extent plus
// global_search_margin_xy_m / _z_m (xy capped at global_max_window_xy_m, which bounds the number of
// branch-and-bound roots: (2w / (r 2^(depth-1)))^2 per yaw step), the full 360 deg of yaw, roll and
// pitch from the sweep's gravity-aligned estimate.
// Cost: how long a map-wide search takes is set by pruning, so global searches use a matcher of their
// own on the submap's stored levels (built per submap search and dropped after it: not cached, not in
// matchers_built; memory stays within the cache bound plus one pyramid per worker). It prunes with
// the global threshold and with (1 + global_ambiguity_ratio) x the best counted score of the submaps
// searched so far (nothing above that can change the outcome; the outcome is filtered the same way
// afterwards, so it does not depend on the order the workers took the submaps in), and steps yaw by
// global_angular_step_deg / uses global_depth if set. Two passes: first every submap at
// global_first_pass_fraction x the threshold (a true placement usually passes it, and its score then
// prunes the rest hard), then at the full threshold only the submaps the first pass neither matched
// nor already searched that wide (such a submap has the same best leaf under any later threshold).
// While a placement waits for confirmation, the submaps near it are searched first.
// Decision: a submap's best match counts if the matcher accepts it (verification included) and it
// passes the stricter global thresholds (global_max_mean_abs_tsdf_m, _min_overlap_fraction): a
// map-wide search meets far more look-alike places than a local one. The lowest counted score (ties:
// lower submap index) is the candidate placement (the T_world_local it implies); if a distinct
// placement (differing by more than global_agreement_m / _deg) scores at most (1 +
// global_ambiguity_ratio) times that, the search is ambiguous and gives nothing (a ratio, because
// scores scale with the truncation distance of the searched level). A candidate is adopted only when
// global_confirmations consecutive global searches (different sweeps, odometry between them) agree:
// branch and bound reports only the best pose of each submap, so a rival placement inside one submap
// (a repeated corridor, a symmetric room) escapes the ratio test, while a wrong fix rarely agrees with
// one made from another viewpoint, and a wrong fix is worse than none.
// Adopting sets T_world_local, re-seeds this session's sweep nodes with it and adds the agreeing
// matches as loop closures (then solved as usual). One global search is in flight at a time; its
// submaps are handed out to up to search_pool.num_threads pool jobs (add_sweep() never waits for it),
// and its outcome is taken like the other searches' (lockstep: at a solve point, after all searches,
// so lockstep runs stay reproducible). A background solve requested before a fix is discarded when it
// returns (its poses come from the old placement).
//
// Frames: "local" is the odometry frame of the producer, "world" the optimised map frame (node 0, the
// first sweep or submap seen, is held fixed, so world starts equal to local; in localisation "world" is
// the loaded map's frame). Points are in the base frame at the sweep's T_local_base.
// Not thread-safe: one thread calls add_sweep()/finish(); statistics() and T_world_local() from the
// same thread.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/constraint_search/branch_and_bound_matcher_3d.h"
#include "cairn/mapping/constraint_search/constraint_search_pool.h"
#include "cairn/mapping/pose_graph/pose_graph_3d.h"
#include "cairn/mapping/slam3d/global_slam_3d_state_file.h"
#include "cairn/mapping/slam3d/submap_3d.h"

namespace cairn::mapping {

enum class GlobalSlam3dMode { kMapping, kLocalization };

struct GlobalSlam3dOptions {
  // Huber from 5 whitened units (0.5 m at the default loop-closure weight): a true closure against a
  // long, stiff chain of half-overlapping submaps must still pull fully; only gross outliers are capped.
  PoseGraph3dOptions pose_graph{.huber_scale = 5.0};
  BranchAndBoundMatcher3dOptions matcher;
  ConstraintSearchPoolOptions search_pool;     // worker threads and queue bound (a full queue drops searches)
  double local_translation_weight = 10.0;      // 1/m, sqrt-information of submap->sweep and sweep->sweep constraints
  double local_rotation_weight = 100.0;        // 1/rad
  double loop_closure_translation_weight = 10.0;  // 1/m, sqrt-information of loop closures
  double loop_closure_rotation_weight = 100.0;    // 1/rad
  double max_constraint_distance_m = 15.0;     // candidate submaps: origin within this of the sweep's estimate
  std::size_t max_candidate_submaps = 6;       // nearest first
  std::size_t search_every_nth_sweep = 5;      // new sweeps matched against older finished submaps; 0 = never
  std::size_t sweeps_per_finished_submap = 5;  // of a finished submap's sweeps, matched against other submaps; 0 = none
  std::size_t min_submap_separation = 2;       // target index differs by at least this from the sweep's submaps
  std::size_t optimize_every_n_sweeps = 20;    // sweeps between solves (solves need new loop closures); >= 1
  std::size_t max_points_per_search = 1500;    // matching cloud: voxel-filtered, then every k-th point
  double matching_voxel_m = 0.2;               // voxel filter edge of the matching cloud; 0 = none
  std::size_t max_cached_matchers = 16;        // pyramids kept (least recently used dropped, rebuilt on demand); 0 = all
  bool lockstep = false;                       // wait for searches and solve synchronously at solve points

  // Localisation against a loaded map (from_state / load; kMapping: ignored).
  GlobalSlam3dMode mode = GlobalSlam3dMode::kMapping;
  Rigid3d initial_T_world_local;               // the new local frame in the map until the first solve
  std::size_t relocalization_after_rejections = 10;  // searches in a row without a match; 0 = never relocalise
  double relocalization_window_xy_m = 6.0;     // half-widths of the relocalisation search
  double relocalization_window_deg = 45.0;
  // Global search (localisation only; see the contract at the top).
  bool unknown_initial_pose = false;           // place the new local frame by the global search (initial_T_world_local unused)
  std::size_t global_search_after_rejections = 0;  // searches in a row without a match before a global one; 0 = never
  double global_search_margin_xy_m = 2.0;      // added to the half-extent of a submap's sweep positions
  double global_search_margin_z_m = 0.3;
  double global_max_window_xy_m = 20.0;        // cap of a submap's xy half-width (bounds time)
  double global_max_mean_abs_tsdf_m = 0.0;     // stricter score threshold of global matches; 0 = matcher's
  double global_min_overlap_fraction = 0.0;    // stricter overlap of global matches; 0 = matcher's
  double global_angular_step_deg = 0.0;        // yaw step of global searches; 0 = matcher's
  double global_first_pass_fraction = 0.5;     // first pass over all submaps at this x the threshold; 0 = one pass
  int global_depth = 0;                        // pyramid heights of global searches; 0 = matcher's
  double global_ambiguity_ratio = 0.5;         // a distinct placement scoring <= (1 + this) x the best: no fix
  std::size_t global_confirmations = 2;        // consecutive agreeing global searches before a fix; >= 1
  double global_agreement_m = 0.5;             // placements (T_world_local) this close agree ...
  double global_agreement_deg = 5.0;           // ... (and differ from distinct ones)
};

struct GlobalSlam3dStatistics {
  std::size_t sweeps = 0;
  std::size_t submaps = 0;
  std::size_t finished_submaps = 0;
  std::size_t searches = 0;          // sweep-vs-submap branch-and-bound matches run
  std::size_t accepted = 0;          // accepted matches = loop-closure constraints added
  std::size_t rejected = 0;          // searches without an accepted match
  std::size_t failed_searches = 0;   // matcher errors (no usable point, submap without known voxels)
  std::size_t dropped_searches = 0;  // not run: the pool's queue was full
  std::size_t matchers_built = 0;    // branch-and-bound pyramids built (rebuilds after eviction included)
  std::size_t matcher_memory_bytes = 0;  // storage of the pyramids cached now
  std::size_t optimizations = 0;     // successful solves whose result was applied
  std::size_t failed_optimizations = 0;
  double search_cpu_s = 0.0;         // worker time in searches and pyramid builds, summed over the workers
  double optimization_s = 0.0;       // solve time, summed
  // Loaded state and localisation (zero otherwise).
  std::size_t loaded_sweeps = 0;     // sweeps of the loaded state (in `sweeps`)
  std::size_t localization_sweeps = 0;      // localisation: this session's sweeps
  std::size_t localization_searched_sweeps = 0;  // ... of them matched against the map (searches submitted)
  std::size_t localization_matched_sweeps = 0;   // ... of them with at least one accepted match
  std::size_t relocalizations = 0;   // sweeps searched with the relocalisation window
  std::size_t global_searches = 0;   // sweeps matched against every loaded submap (outcome taken)
  std::size_t global_fixes = 0;      // placements adopted from global searches
  std::size_t global_ambiguous = 0;  // global searches given up: a distinct placement scored about as well
  double global_search_cpu_s = 0.0;  // worker CPU time of the global searches (also in search_cpu_s)
  double last_global_search_wall_s = 0.0;  // submission to last submap searched, of the newest global search
};

class GlobalSlam3d {
 public:
  // Throws std::invalid_argument for inconsistent options (non-positive weights, negative voxel,
  // optimize_every_n_sweeps = 0, invalid pool or pose-graph options, negative global margins or
  // thresholds, global_confirmations = 0). Matcher options can only be
  // checked against a submap's map: if they do not fit it (e.g. map_level beyond its levels), that
  // submap's searches fail and are counted in failed_searches.
  explicit GlobalSlam3d(const GlobalSlam3dOptions& options);

  // Rebuilds an object from an exported state (see the contract at the top: mapping continues, or
  // localisation with options.mode = kLocalization). Throws std::invalid_argument if the state is
  // inconsistent or does not fit the options (stored levels from another matcher.map_level).
  static std::unique_ptr<GlobalSlam3d> from_state(GlobalSlam3dState state, const GlobalSlam3dOptions& options);
  // load_global_slam_3d_state + from_state; Error (naming the file) for a bad file or a state that
  // does not fit the options.
  static Result<std::unique_ptr<GlobalSlam3d>> load(const std::filesystem::path& path, const GlobalSlam3dOptions& options);

  // The whole state. Call after finish(): searches still running and a background solve in flight are
  // not in it. It reads the active submaps' maps: call it from the producer's thread, or once the
  // producer no longer writes them. In localisation: the loaded map (its nodes fixed) plus this
  // session's sweeps.
  GlobalSlam3dState export_state() const;
  // export_state() + save_global_slam_3d_state.
  Result<void> save(const std::filesystem::path& path) const;
  ~GlobalSlam3d();
  GlobalSlam3d(const GlobalSlam3d&) = delete;
  GlobalSlam3d& operator=(const GlobalSlam3d&) = delete;

  // After each registered sweep: its time, T_local_base at the sweep end, its motion-compensated points
  // in the base frame at that time (any density; non-finite points are skipped, the cloud is filtered
  // inside), and every submap the sweep was inserted into (the active ones and any that finished with
  // this sweep; Submap3d::finished() tells which). A submap is read (beyond T_local_submap() and
  // finished()) only once finished, so the producer may keep writing the active ones. Active submaps
  // are kept alive by this object; when one finishes, its levels from matcher.map_level on are copied
  // (MultiResolutionTsdf3d::copy_of_levels, for the searches) and the submap itself is released. Empty points or no submaps are allowed (the sweep is then only chained
  // to the previous one and never searched). Returns the sweep's index (0, 1, ... in call order).
  // Throws std::invalid_argument (nothing added) if T_local_base is not finite: a producer bug.
  std::size_t add_sweep(Time time, const Rigid3d& T_local_base, std::span<const Eigen::Vector3f> points_in_base,
                        std::span<const std::shared_ptr<const Submap3d>> inserted_into);

  // World (map) from local (odometry) frame; identity until the first optimisation result is applied.
  Rigid3d T_world_local() const;
  // Current global estimate of every sweep so far, in input order (localisation: this session's only).
  std::vector<Rigid3d> trajectory() const;
  std::vector<Time> trajectory_stamps() const;

  // Waits for all searches and a running solve, adds every found constraint and runs one last
  // synchronous optimisation (when any loop closure exists); returns trajectory(). Sweeps may still be
  // added afterwards.
  std::vector<Rigid3d> finish();

  GlobalSlam3dStatistics statistics() const;
  const PoseGraph3d& pose_graph() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::mapping
