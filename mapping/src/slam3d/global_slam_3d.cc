#include "cairn/mapping/slam3d/global_slam_3d.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_3d.h"

namespace cairn::mapping {
namespace {

Matrix6d information(double translation_weight, double rotation_weight) {
  const double t = translation_weight * translation_weight;
  const double r = rotation_weight * rotation_weight;
  Matrix6d out = Matrix6d::Zero();
  out.diagonal() << t, t, t, r, r, r;
  return out;
}

// CPU time of the calling thread (the workers' share of the search cost, not wall time).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct VoxelKey {
  std::int64_t x, y, z;
  bool operator==(const VoxelKey&) const = default;
};
struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(k.x) * 73856093ULL) ^
                                    (static_cast<std::uint64_t>(k.y) * 19349663ULL) ^
                                    (static_cast<std::uint64_t>(k.z) * 83492791ULL));
  }
};

constexpr double kMaxPointRangeM = 1e4;  // farther "points" are corrupt data (and would overflow voxel keys)

// First finite point of every voxel (in input order), then every k-th so at most max_points remain.
std::vector<Eigen::Vector3d> matching_cloud(std::span<const Eigen::Vector3f> points, double voxel_m,
                                            std::size_t max_points) {
  std::vector<Eigen::Vector3d> kept;
  std::unordered_map<VoxelKey, std::size_t, VoxelKeyHash> seen;
  for (const Eigen::Vector3f& pf : points) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    if (p.cwiseAbs().maxCoeff() > kMaxPointRangeM) continue;
    if (voxel_m > 0.0) {
      const VoxelKey key{static_cast<std::int64_t>(std::floor(p.x() / voxel_m)),
                         static_cast<std::int64_t>(std::floor(p.y() / voxel_m)),
                         static_cast<std::int64_t>(std::floor(p.z() / voxel_m))};
      if (!seen.emplace(key, kept.size()).second) continue;
    }
    kept.push_back(p);
  }
  if (kept.size() <= max_points) return kept;
  const std::size_t stride = (kept.size() + max_points - 1) / max_points;
  std::vector<Eigen::Vector3d> out;
  out.reserve(max_points);
  for (std::size_t i = 0; i < kept.size(); i += stride) out.push_back(kept[i]);
  return out;
}

bool finite(const Rigid3d& T) { return T.translation().allFinite() && T.rotation().coeffs().allFinite(); }

// Index consistency of a state built by hand (a loaded file is checked while it is read).
void check_state(const GlobalSlam3dState& s, const GlobalSlam3dOptions& o) {
  const auto bad = [](const std::string& what) { throw std::invalid_argument("GlobalSlam3d::from_state: " + what); };
  const std::size_t n = s.nodes.size();
  for (const GlobalSlam3dState::Sweep& sweep : s.sweeps) {
    if (sweep.graph_node >= n || s.nodes[sweep.graph_node].kind != PoseGraphNodeKind3d::kScan) bad("sweep without its scan node");
    for (const std::size_t m : sweep.submaps) {
      if (m >= s.submaps.size()) bad("sweep inserted into a submap that does not exist");
    }
  }
  bool stored = false;
  for (const GlobalSlam3dState::Submap& m : s.submaps) {
    if (m.graph_node >= n || s.nodes[m.graph_node].kind != PoseGraphNodeKind3d::kSubmap) bad("submap without its submap node");
    for (const std::size_t sweep : m.sweeps) {
      if (sweep >= s.sweeps.size()) bad("submap holding a sweep that does not exist");
    }
    if (has_stored_levels(m.map_state)) {
      stored = true;
      if (m.levels.size() != s.levels.size() || s.levels.empty()) bad("stored submap whose levels differ from the geometry");
    }
  }
  if (stored && s.map_level != o.matcher.map_level) {
    bad("the submaps were stored from level " + std::to_string(s.map_level) + ", the options search level " +
        std::to_string(o.matcher.map_level));
  }
  for (const PoseGraphConstraint3d& c : s.constraints) {
    if (c.from_node >= n || c.to_node >= n) bad("constraint to a node that does not exist");
  }
  for (const auto& [sweep, submap] : s.searched) {
    if (sweep >= s.sweeps.size() || submap >= s.submaps.size()) bad("searched pair out of range");
  }
}

const GlobalSlam3dOptions& validated(const GlobalSlam3dOptions& o) {
  if (!(o.local_translation_weight > 0.0) || !(o.local_rotation_weight > 0.0) ||
      !(o.loop_closure_translation_weight > 0.0) || !(o.loop_closure_rotation_weight > 0.0)) {
    throw std::invalid_argument("GlobalSlam3d: constraint weights must be > 0");
  }
  if (!(o.matching_voxel_m >= 0.0)) throw std::invalid_argument("GlobalSlam3d: matching_voxel_m must be >= 0");
  if (!(o.max_constraint_distance_m >= 0.0)) {
    throw std::invalid_argument("GlobalSlam3d: max_constraint_distance_m must be >= 0");
  }
  if (o.optimize_every_n_sweeps == 0) throw std::invalid_argument("GlobalSlam3d: optimize_every_n_sweeps must be >= 1");
  if (o.max_points_per_search == 0) throw std::invalid_argument("GlobalSlam3d: max_points_per_search must be >= 1");
  if (!(o.relocalization_window_xy_m >= 0.0) || !(o.relocalization_window_deg >= 0.0)) {
    throw std::invalid_argument("GlobalSlam3d: relocalisation windows must be >= 0");
  }
  if (!finite(o.initial_T_world_local)) throw std::invalid_argument("GlobalSlam3d: initial_T_world_local is not finite");
  if (!(o.global_search_margin_xy_m >= 0.0) || !(o.global_search_margin_z_m >= 0.0) ||
      !(o.global_max_window_xy_m >= 0.0) || !(o.global_max_mean_abs_tsdf_m >= 0.0) ||
      !(o.global_min_overlap_fraction >= 0.0) || !(o.global_min_overlap_fraction <= 1.0) ||
      !(o.global_ambiguity_ratio >= 0.0) || !(o.global_agreement_m >= 0.0) || !(o.global_agreement_deg >= 0.0)) {
    throw std::invalid_argument("GlobalSlam3d: global search margins, windows and thresholds must be >= 0 (overlap <= 1)");
  }
  if (!(o.global_first_pass_fraction >= 0.0) || !(o.global_first_pass_fraction <= 1.0)) {
    throw std::invalid_argument("GlobalSlam3d: global_first_pass_fraction must be in [0, 1]");
  }
  if (!(o.global_angular_step_deg >= 0.0) || o.global_depth < 0 || o.global_depth > 12) {
    throw std::invalid_argument("GlobalSlam3d: global_angular_step_deg must be >= 0 and global_depth in [0, 12]");
  }
  if (o.global_confirmations == 0) throw std::invalid_argument("GlobalSlam3d: global_confirmations must be >= 1");
  return o;
}

// Two placements of the local frame in the map agree when their translations and yaws (the frames are
// gravity-aligned, so yaw is the rotation) are within the tolerances.
bool placements_agree(const Rigid3d& a, const Rigid3d& b, const GlobalSlam3dOptions& o) {
  return (a.translation() - b.translation()).norm() <= o.global_agreement_m &&
         a.rotation().angularDistance(b.rotation()) <= o.global_agreement_deg * std::numbers::pi / 180.0;
}

}  // namespace

struct GlobalSlam3d::Impl {
  // The branch-and-bound matcher of one finished submap: built by the first search that needs it,
  // dropped when it is the least recently used beyond max_cached_matchers, rebuilt on demand.
  struct MatcherSlot {
    // The finished submap's levels from matcher.map_level on, which the matcher refers to: the full
    // submap (its fine level is most of its memory) is released when it finishes.
    std::shared_ptr<const MultiResolutionTsdf3d> map;
    std::mutex mutex;  // guards the three below; held during a build so a second worker waits for it
    std::shared_ptr<const BranchAndBoundMatcher3d> matcher;
    std::size_t memory_bytes = 0;
    bool unusable = false;       // the build failed (bad options, no known voxels): never retried
    std::uint64_t last_use = 0;  // guarded by results_mutex
  };
  struct SweepRecord {
    Time time;
    Rigid3d T_local_base;
    std::size_t graph_node = 0;
    std::vector<std::size_t> submaps;  // inserted into
    std::shared_ptr<const std::vector<Eigen::Vector3d>> matching_points;  // null when empty
    bool matched = false;  // an accepted match of this sweep was added
  };
  struct SubmapRecord {
    std::shared_ptr<const Submap3d> submap;  // until it finishes
    Rigid3d T_local_submap;
    std::size_t graph_node = 0;
    std::vector<std::size_t> sweeps;  // inserted into it
    std::shared_ptr<MatcherSlot> matcher;  // set when finished
    bool saved_active = false;  // loaded as an active submap: the producer may pass it again
    // Unfinished when saved, its searched levels as of saving (kActiveStored): exported again as such;
    // in localisation also the matcher's map. Dropped when the producer passes the submap again.
    std::shared_ptr<const MultiResolutionTsdf3d> saved_active_map;
  };
  // A search's outcome; rejected ones only feed the relocalisation streak.
  struct Found {
    std::size_t sweep = 0;
    std::size_t submap = 0;
    Rigid3d T_submap_base;
    bool accepted = false;
  };
  // One map-wide search of a sweep: its targets are pulled by up to num_threads pool jobs (an atomic
  // cursor); the job finishing the last target publishes it to global_done.
  struct GlobalSearch {
    struct Target {
      std::size_t submap = 0;
      Rigid3d seed;  // T_submap_base at the window centre
      double xy_m = 0.0;
      double z_m = 0.0;
      std::shared_ptr<MatcherSlot> slot;
    };
    struct Outcome {
      bool failed = true;  // matcher error or not run
      BranchAndBoundMatch3d match;
    };
    std::size_t sweep = 0;
    std::shared_ptr<const std::vector<Eigen::Vector3d>> points;
    std::vector<Target> targets;
    std::vector<Outcome> outcomes;    // index = target; each written by the one job that ran it
    std::vector<Outcome> first_pass;  // same, first pass (global_first_pass_fraction > 0)
    std::unique_ptr<std::atomic<bool>[]> first_counted;      // the first pass found a counted match
    std::unique_ptr<std::atomic<double>[]> first_threshold;  // the first pass's threshold once it is done, else < 0
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::atomic<double> best_score{std::numeric_limits<double>::infinity()};  // of the counted matches so far
    std::chrono::steady_clock::time_point submitted;
    double wall_s = 0.0;  // written by the publishing job
  };
  // A placement from a global search waiting for confirmation.
  struct GlobalCandidate {
    Rigid3d T_world_local;
    std::size_t confirmations = 0;
    std::vector<Found> matches;  // agreeing matches of every confirming search (loop closures on adoption)
  };

  explicit Impl(const GlobalSlam3dOptions& o) : options(validated(o)), graph(o.pose_graph) {
    global_matcher_options = options.matcher;
    global_matcher_options.map_level = 0;  // the stored copy starts at the searched level
    global_matcher_options.prune_with_acceptance_threshold = true;
    if (options.global_max_mean_abs_tsdf_m > 0.0) {
      global_matcher_options.max_mean_abs_tsdf_m = std::min(options.matcher.max_mean_abs_tsdf_m, options.global_max_mean_abs_tsdf_m);
    }
    if (options.global_angular_step_deg > 0.0) global_matcher_options.angular_step_deg = options.global_angular_step_deg;
    if (options.global_depth > 0) global_matcher_options.depth = options.global_depth;
    pool = std::make_unique<ConstraintSearchPool>(o.search_pool);
    if (!o.lockstep) background = std::make_unique<BackgroundPoseGraphOptimizer3d>();
  }

  bool localizing() const { return options.mode == GlobalSlam3dMode::kLocalization; }

  void restore(const GlobalSlam3dState& s) {
    check_state(s, options);
    const bool frozen = localizing();
    for (std::size_t i = 0; i < s.nodes.size(); ++i) {
      graph.add_node(s.nodes[i].kind, s.nodes[i].pose);
      graph.set_fixed(i, frozen || s.nodes[i].fixed);
    }
    // Frozen: constraints between fixed nodes change no solve; they are kept aside for export_state().
    if (frozen) {
      frozen_constraints = s.constraints;
    } else {
      for (const PoseGraphConstraint3d& c : s.constraints) graph.add_constraint(c);
    }
    for (const GlobalSlam3dState::Submap& m : s.submaps) {
      SubmapRecord record;
      record.T_local_submap = m.T_local_submap;
      record.graph_node = m.graph_node;
      record.sweeps = m.sweeps;
      if (m.map_state == SubmapMapState3d::kActiveStored) {
        record.saved_active_map = std::make_shared<const MultiResolutionTsdf3d>(tsdf_from_levels_3d(s.levels, m.levels));
        if (frozen) {  // the map as it was when saved is the best there is of that place
          record.matcher = std::make_shared<MatcherSlot>();
          record.matcher->map = record.saved_active_map;
        } else {
          record.saved_active = true;
        }
      } else if (m.map_state == SubmapMapState3d::kActive) {
        record.saved_active = !frozen;
      } else {
        record.matcher = std::make_shared<MatcherSlot>();
        if (m.map_state == SubmapMapState3d::kStored) {
          record.matcher->map = std::make_shared<const MultiResolutionTsdf3d>(tsdf_from_levels_3d(s.levels, m.levels));
        } else {
          record.matcher->unusable = true;
        }
      }
      submaps.push_back(std::move(record));
    }
    for (const GlobalSlam3dState::Sweep& in : s.sweeps) {
      SweepRecord sweep;
      sweep.time = in.time;
      sweep.T_local_base = in.T_local_base;
      sweep.graph_node = in.graph_node;
      sweep.submaps = in.submaps;
      if (!in.matching_points.empty()) {
        std::vector<Eigen::Vector3d> points;
        points.reserve(in.matching_points.size());
        for (const Eigen::Vector3f& p : in.matching_points) points.push_back(p.cast<double>());
        sweep.matching_points = std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(points));
      }
      sweeps.push_back(std::move(sweep));
    }
    searched.insert(s.searched.begin(), s.searched.end());
    loaded_sweeps = s.sweeps.size();
    finished_submaps = s.finished_submaps;
    if (frozen) {
      first_own_sweep = sweeps.size();
      T_world_local = options.initial_T_world_local;
      awaiting_first_fix = options.unknown_initial_pose;
      if (awaiting_first_fix) T_world_local = Rigid3d();  // a placeholder until the global search places the frame
      return;  // the session's counters start at zero
    }
    T_world_local = s.T_world_local;
    sweeps_since_solve = s.sweeps_since_solve;
    pending_closures = s.pending_closures;
    loop_closures = s.loop_closures;
    dropped_searches = s.dropped_searches;
    optimizations = s.optimizations;
    failed_optimizations = s.failed_optimizations;
    searches = s.searches;
    rejected = s.rejected;
    failed_searches = s.failed_searches;
  }

  GlobalSlam3dState export_state() const {
    GlobalSlam3dState s;
    s.map_level = options.matcher.map_level;
    // The producer's unfinished submaps as they are now (their searched levels), so a localisation in
    // this map can use the place the run ended in.
    std::vector<std::shared_ptr<const MultiResolutionTsdf3d>> active_maps(submaps.size());
    for (std::size_t i = 0; i < submaps.size(); ++i) {
      const SubmapRecord& m = submaps[i];
      if (m.submap) {
        try {
          active_maps[i] = std::make_shared<const MultiResolutionTsdf3d>(m.submap->map().copy_of_levels(options.matcher.map_level));
        } catch (const std::out_of_range&) {
          // options that do not fit the submap: stored without a map
        }
      } else if (m.saved_active_map) {
        active_maps[i] = m.saved_active_map;
      }
    }
    const auto set_geometry = [&s](const MultiResolutionTsdf3d& map) {
      for (int i = 0; i < map.level_count(); ++i) {
        s.levels.push_back({map.level(i).resolution_m(), map.level(i).truncation_distance_m()});
      }
    };
    for (const SubmapRecord& m : submaps) {
      if (m.matcher && m.matcher->map) {
        set_geometry(*m.matcher->map);
        break;
      }
    }
    if (s.levels.empty()) {
      for (const auto& map : active_maps) {
        if (map) {
          set_geometry(*map);
          break;
        }
      }
    }
    for (const SweepRecord& in : sweeps) {
      GlobalSlam3dState::Sweep sweep;
      sweep.time = in.time;
      sweep.T_local_base = in.T_local_base;
      sweep.graph_node = in.graph_node;
      sweep.submaps = in.submaps;
      if (in.matching_points) {
        // The cloud comes from float input (matching_cloud), so float storage is exact.
        sweep.matching_points.reserve(in.matching_points->size());
        for (const Eigen::Vector3d& p : *in.matching_points) sweep.matching_points.push_back(p.cast<float>());
      }
      s.sweeps.push_back(std::move(sweep));
    }
    for (std::size_t index = 0; index < submaps.size(); ++index) {
      const SubmapRecord& in = submaps[index];
      GlobalSlam3dState::Submap m;
      m.T_local_submap = in.T_local_submap;
      m.graph_node = in.graph_node;
      m.sweeps = in.sweeps;
      if (const std::shared_ptr<const MultiResolutionTsdf3d>& active_map = active_maps[index]) {
        if (active_map->level_count() == static_cast<int>(s.levels.size())) {
          m.map_state = SubmapMapState3d::kActiveStored;
          for (int i = 0; i < active_map->level_count(); ++i) m.levels.push_back(export_tsdf_blocks_3d(active_map->level(i)));
        }
      } else if (in.matcher) {
        const std::lock_guard<std::mutex> lock(in.matcher->mutex);
        const bool fits = in.matcher->map && in.matcher->map->level_count() == static_cast<int>(s.levels.size());
        if (in.matcher->unusable || !fits) {
          m.map_state = SubmapMapState3d::kUnusable;
        } else {
          m.map_state = SubmapMapState3d::kStored;
          for (int i = 0; i < in.matcher->map->level_count(); ++i) {
            m.levels.push_back(export_tsdf_blocks_3d(in.matcher->map->level(i)));
          }
        }
      }
      s.submaps.push_back(std::move(m));
    }
    for (std::size_t i = 0; i < graph.node_count(); ++i) s.nodes.push_back({graph.kind(i), graph.pose(i), graph.is_fixed(i)});
    s.constraints = frozen_constraints;
    s.constraints.insert(s.constraints.end(), graph.constraints().begin(), graph.constraints().end());
    s.searched.assign(searched.begin(), searched.end());
    s.T_world_local = T_world_local;
    s.sweeps_since_solve = sweeps_since_solve;
    s.pending_closures = pending_closures;
    s.loop_closures = loop_closures;
    s.finished_submaps = finished_submaps;
    s.dropped_searches = dropped_searches;
    s.optimizations = optimizations;
    s.failed_optimizations = failed_optimizations + (background ? background->failed_count() : 0);
    const std::lock_guard<std::mutex> lock(results_mutex);
    s.searches = searches;
    s.rejected = rejected;
    s.failed_searches = failed_searches;
    return s;
  }

  ~Impl() {
    stopping = true;  // queued searches return at once
    pool->shutdown();
  }

  std::size_t add_sweep(Time time, const Rigid3d& T_local_base, std::span<const Eigen::Vector3f> points,
                        std::span<const std::shared_ptr<const Submap3d>> inserted_into) {
    if (!finite(T_local_base)) throw std::invalid_argument("GlobalSlam3d::add_sweep: T_local_base is not finite");
    if (!options.lockstep) {
      take_background_result();
      pending_closures += collect_found();
      pending_closures += collect_global();
    }
    const std::size_t index = sweeps.size();
    SweepRecord sweep;
    sweep.time = time;
    sweep.T_local_base = T_local_base;
    for (const std::shared_ptr<const Submap3d>& submap : inserted_into) {
      if (!submap || localizing()) continue;  // localisation adds no submap nodes
      const std::size_t s = submap_index(submap);
      if (std::find(sweep.submaps.begin(), sweep.submaps.end(), s) == sweep.submaps.end()) sweep.submaps.push_back(s);
    }
    sweep.graph_node = graph.add_node(PoseGraphNodeKind3d::kScan, T_world_local * T_local_base);
    for (const std::size_t s : sweep.submaps) {
      SubmapRecord& record = submaps[s];
      PoseGraphConstraint3d c;
      c.from_node = record.graph_node;
      c.to_node = sweep.graph_node;
      c.T_from_to = record.T_local_submap.inverse() * T_local_base;
      c.information = information(options.local_translation_weight, options.local_rotation_weight);
      c.kind = PoseGraphConstraintKind3d::kLocalMatch;
      graph.add_constraint(c);
      record.sweeps.push_back(index);
    }
    if (sweeps.size() > first_own_sweep) {  // localisation: the loaded sweeps are another local frame
      const SweepRecord& previous = sweeps.back();
      PoseGraphConstraint3d c;
      c.from_node = previous.graph_node;
      c.to_node = sweep.graph_node;
      c.T_from_to = previous.T_local_base.inverse() * T_local_base;
      c.information = information(options.local_translation_weight, options.local_rotation_weight);
      c.kind = PoseGraphConstraintKind3d::kOdometry;
      graph.add_constraint(c);
    }
    std::vector<Eigen::Vector3d> cloud = matching_cloud(points, options.matching_voxel_m, options.max_points_per_search);
    if (!cloud.empty()) sweep.matching_points = std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(cloud));
    sweeps.push_back(std::move(sweep));

    for (const std::size_t s : sweeps.back().submaps) {
      SubmapRecord& record = submaps[s];
      if (record.matcher || !record.submap->finished()) continue;
      record.matcher = std::make_shared<MatcherSlot>();
      try {
        record.matcher->map = std::make_shared<const MultiResolutionTsdf3d>(
            record.submap->map().copy_of_levels(options.matcher.map_level));
      } catch (const std::out_of_range&) {
        record.matcher->unusable = true;  // its searches count as failed
      }
      submap_by_pointer.erase(record.submap.get());  // its address may be reused once released
      record.submap.reset();
      ++finished_submaps;
      search_finished_submap(s);
    }
    if (options.search_every_nth_sweep > 0 && (index - first_own_sweep) % options.search_every_nth_sweep == 0) {
      if (wants_global_search() && !global_in_flight && sweeps[index].matching_points) {
        start_global_search(index);
      } else if (!awaiting_first_fix) {
        search_sweep(index);
      }
    }

    if (++sweeps_since_solve >= options.optimize_every_n_sweeps) solve_point();
    return index;
  }

  std::size_t submap_index(const std::shared_ptr<const Submap3d>& submap) {
    const auto [it, inserted] = submap_by_pointer.try_emplace(submap.get(), submaps.size());
    if (inserted) {
      // A saved active submap coming back (the producer continues it): the same origin, bit for bit.
      const Rigid3d& origin = submap->T_local_submap();
      for (std::size_t s = 0; s < submaps.size(); ++s) {
        SubmapRecord& saved = submaps[s];
        if (!saved.saved_active || saved.T_local_submap.translation() != origin.translation() ||
            saved.T_local_submap.rotation().coeffs() != origin.rotation().coeffs()) {
          continue;
        }
        saved.saved_active = false;
        saved.saved_active_map.reset();  // the producer's submap supersedes the saved copy
        saved.submap = submap;
        it->second = s;
        return s;
      }
      SubmapRecord record;
      record.submap = submap;
      record.T_local_submap = submap->T_local_submap();
      record.graph_node = graph.add_node(PoseGraphNodeKind3d::kSubmap, T_world_local * record.T_local_submap);
      submaps.push_back(std::move(record));
    }
    return it->second;
  }

  void solve_point() {
    sweeps_since_solve = 0;
    if (options.lockstep) {
      pool->wait_idle();
      pending_closures += collect_found();
      pending_closures += collect_global();
      if (pending_closures > 0) optimize_now();
      return;
    }
    if (pending_closures == 0 || stale_background_solve) return;  // stale: wait for it before the next
    background->request_optimization(graph);
    pending_closures = 0;
  }

  // Finished submaps the sweep may be matched against: not its own or their neighbours, origin within
  // the search distance of the sweep's estimate, nearest first.
  std::vector<std::size_t> candidate_targets(std::size_t sweep_index, double extra_distance_m) const {
    const SweepRecord& sweep = sweeps[sweep_index];
    const Eigen::Vector3d position = graph.pose(sweep.graph_node).translation();
    const std::size_t separation = std::max<std::size_t>(1, options.min_submap_separation);
    std::vector<std::pair<double, std::size_t>> by_distance;
    for (std::size_t t = 0; t < submaps.size(); ++t) {
      if (!submaps[t].matcher) continue;
      const bool too_close = std::any_of(sweep.submaps.begin(), sweep.submaps.end(), [&](std::size_t s) {
        return (t > s ? t - s : s - t) < separation;
      });
      if (too_close) continue;
      const double d = (graph.pose(submaps[t].graph_node).translation() - position).norm();
      if (d <= options.max_constraint_distance_m + extra_distance_m) by_distance.emplace_back(d, t);
    }
    std::sort(by_distance.begin(), by_distance.end());
    if (by_distance.size() > options.max_candidate_submaps) by_distance.resize(options.max_candidate_submaps);
    std::vector<std::size_t> out;
    for (const auto& [d, t] : by_distance) out.push_back(t);
    return out;
  }

  void search_sweep(std::size_t sweep_index) {
    if (!sweeps[sweep_index].matching_points) return;
    const bool own = sweep_index >= first_own_sweep;
    const bool wide = localizing() && own && options.relocalization_after_rejections > 0 &&
                      searches_without_match >= options.relocalization_after_rejections;
    const std::vector<std::size_t> targets = candidate_targets(sweep_index, wide ? options.relocalization_window_xy_m : 0.0);
    if (localizing() && own && !targets.empty()) {
      ++localization_searched_sweeps;
      if (wide) ++relocalizations;
    }
    for (const std::size_t target : targets) submit_search(sweep_index, target, wide);
  }

  // Localisation without a usable estimate: no fix yet, or too many searches in a row failed.
  bool wants_global_search() const {
    if (!localizing()) return false;
    if (awaiting_first_fix) return true;
    return options.global_search_after_rejections > 0 && searches_without_match >= options.global_search_after_rejections;
  }

  // The window of a loaded submap: the box of its sweeps' positions in the submap frame plus margins.
  GlobalSearch::Target global_target(std::size_t t, const Rigid3d& T_world_base_estimate) const {
    const SubmapRecord& m = submaps[t];
    Eigen::Vector3d low = Eigen::Vector3d::Zero();
    Eigen::Vector3d high = Eigen::Vector3d::Zero();
    bool any = false;
    for (const std::size_t s : m.sweeps) {
      if (s >= first_own_sweep) continue;  // only the loaded ones share the submap's local frame
      const Eigen::Vector3d p = (m.T_local_submap.inverse() * sweeps[s].T_local_base).translation();
      low = any ? low.cwiseMin(p) : p;
      high = any ? high.cwiseMax(p) : p;
      any = true;
    }
    const Eigen::Vector3d centre = 0.5 * (low + high);
    const Eigen::Vector3d half = 0.5 * (high - low);
    GlobalSearch::Target target;
    target.submap = t;
    // Roll and pitch from the sweep's gravity-aligned estimate; its yaw is arbitrary (all yaws are searched).
    target.seed = Rigid3d(centre, graph.pose(m.graph_node).rotation().inverse() * T_world_base_estimate.rotation());
    target.xy_m = std::min(std::max(half.x(), half.y()) + options.global_search_margin_xy_m, options.global_max_window_xy_m);
    target.z_m = half.z() + options.global_search_margin_z_m;
    target.slot = m.matcher;
    return target;
  }

  void start_global_search(std::size_t sweep_index) {
    auto search = std::make_shared<GlobalSearch>();
    search->sweep = sweep_index;
    search->points = sweeps[sweep_index].matching_points;
    const Rigid3d estimate = graph.pose(sweeps[sweep_index].graph_node);
    for (std::size_t t = 0; t < submaps.size(); ++t) {
      if (!submaps[t].matcher) continue;
      search->targets.push_back(global_target(t, estimate));
      searched.emplace(sweep_index, search->targets.back().submap);
    }
    // A placement waiting for confirmation: its submaps first, so a match there prunes the others early.
    if (global_candidate) {
      const Eigen::Vector3d predicted = (global_candidate->T_world_local * sweeps[sweep_index].T_local_base).translation();
      const auto distance = [&](const GlobalSearch::Target& t) {
        return (graph.pose(submaps[t.submap].graph_node).translation() - predicted).norm();
      };
      std::stable_sort(search->targets.begin(), search->targets.end(),
                       [&](const auto& a, const auto& b) { return distance(a) < distance(b); });
    }
    if (search->targets.empty()) return;
    search->outcomes.resize(search->targets.size());
    search->first_pass.resize(search->targets.size());
    search->first_counted = std::make_unique<std::atomic<bool>[]>(search->targets.size());
    search->first_threshold = std::make_unique<std::atomic<double>[]>(search->targets.size());
    for (std::size_t i = 0; i < search->targets.size(); ++i) search->first_threshold[i].store(-1.0);
    search->submitted = std::chrono::steady_clock::now();
    const std::size_t jobs = std::min<std::size_t>(search->targets.size(), pool->num_threads());
    std::size_t submitted = 0;
    for (std::size_t j = 0; j < jobs; ++j) {
      if (pool->submit([this, search] { run_global_search(search); })) ++submitted;
    }
    if (submitted == 0) {  // the queue is full: a later sweep tries again
      ++dropped_searches;
      for (const GlobalSearch::Target& t : search->targets) searched.erase({sweep_index, t.submap});
      return;
    }
    global_in_flight = true;
    ++localization_searched_sweeps;
  }

  // Runs on a pool thread: pulls targets until none is left; the job that completes the last one
  // publishes the search.
  void run_global_search(const std::shared_ptr<GlobalSearch>& search) {
    GlobalSearch& g = *search;
    const std::size_t n = g.targets.size();
    const bool two_passes = options.global_first_pass_fraction > 0.0;
    const std::size_t items = two_passes ? 2 * n : n;
    for (std::size_t item = g.next.fetch_add(1); item < items; item = g.next.fetch_add(1)) {
      const bool first_pass = two_passes && item < n;
      const std::size_t i = item % n;
      const double start_s = thread_cpu_seconds();
      // First pass: every submap with a tight threshold (cheap, and a true placement usually passes
      // it); second pass: the submaps without a counted match, with the full one.
      GlobalSearch::Outcome& out = first_pass ? g.first_pass[i] : g.outcomes[i];
      const GlobalSearch::Target& t = g.targets[i];
      // Nothing scoring above (1 + ratio) x the best counted match of another submap can change the
      // outcome (neither the best nor a rival), so it is pruned; the outcome is filtered the same way
      // after the search, which makes it independent of the order the workers took the submaps in.
      double threshold = std::min(global_matcher_options.max_mean_abs_tsdf_m,
                                  (1.0 + options.global_ambiguity_ratio) * g.best_score.load());
      if (first_pass) threshold = std::min(threshold, options.global_first_pass_fraction * global_matcher_options.max_mean_abs_tsdf_m);
      // Second pass of a submap whose first pass is done and either counted or already searched as
      // wide as now: the same outcome.
      bool settled = false;
      if (!first_pass && two_passes) {
        const double first_threshold = g.first_threshold[i].load(std::memory_order_acquire);
        settled = first_threshold >= 0.0 && (g.first_counted[i].load(std::memory_order_acquire) || first_threshold >= threshold);
        if (settled) out = g.first_pass[i];
      }
      if (!stopping && !settled) {
        if (const std::shared_ptr<const BranchAndBoundMatcher3d> matcher = global_matcher_for(t.slot, threshold)) {
          Result<BranchAndBoundMatch3d> match = matcher->match(*g.points, t.seed, t.xy_m, t.z_m, 180.0);
          if (match) {
            out.failed = false;
            out.match = *match;
            if (counts(out.match)) {
              double best = g.best_score.load();
              while (out.match.score < best && !g.best_score.compare_exchange_weak(best, out.match.score)) {
              }
              if (first_pass) g.first_counted[i].store(true, std::memory_order_release);
            }
          }
        }
        if (first_pass) g.first_threshold[i].store(threshold, std::memory_order_release);
      }
      const double elapsed_s = thread_cpu_seconds() - start_s;
      {
        const std::lock_guard<std::mutex> lock(results_mutex);
        search_cpu_s += elapsed_s;
        global_search_cpu_s += elapsed_s;
      }
      if (g.done.fetch_add(1, std::memory_order_acq_rel) + 1 == items) {
        // A submap settled in the first pass keeps that outcome (the same best leaf: its score was
        // below every later threshold).
        for (std::size_t k = 0; two_passes && k < n; ++k) {
          if (g.first_counted[k].load(std::memory_order_acquire)) g.outcomes[k] = g.first_pass[k];
        }
        g.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - g.submitted).count();
        const std::lock_guard<std::mutex> lock(results_mutex);
        global_done.push_back(search);
      }
    }
  }

  // The matcher of one global search of one submap, pruning with `threshold`: built for it and dropped
  // after it (not cached: memory stays within the cache bound plus one pyramid per worker).
  std::shared_ptr<const BranchAndBoundMatcher3d> global_matcher_for(const std::shared_ptr<MatcherSlot>& slot, double threshold) {
    {
      const std::lock_guard<std::mutex> lock(slot->mutex);
      if (slot->unusable || !slot->map) return nullptr;
    }
    BranchAndBoundMatcher3dOptions o = global_matcher_options;
    o.max_mean_abs_tsdf_m = threshold;
    try {
      return std::make_shared<const BranchAndBoundMatcher3d>(*slot->map, o);
    } catch (const std::invalid_argument&) {
      return nullptr;
    }
  }

  // A global match that may place the sweep (the matcher's acceptance, verification included, and the
  // global thresholds).
  bool counts(const BranchAndBoundMatch3d& m) const {
    return m.accepted && m.score <= global_matcher_options.max_mean_abs_tsdf_m &&
           m.overlap_fraction >= options.global_min_overlap_fraction;
  }

  // Takes the finished global searches (in sweep order), confirms or adopts their placements; returns
  // the loop closures added.
  std::size_t collect_global() {
    std::vector<std::shared_ptr<GlobalSearch>> taken;
    {
      const std::lock_guard<std::mutex> lock(results_mutex);
      taken.swap(global_done);
    }
    std::sort(taken.begin(), taken.end(), [](const auto& a, const auto& b) { return a->sweep < b->sweep; });
    std::size_t added = 0;
    for (const std::shared_ptr<GlobalSearch>& g : taken) {
      global_in_flight = false;
      ++global_searches;
      last_global_search_wall_s = g->wall_s;
      added += evaluate_global(*g);
    }
    return added;
  }

  std::size_t evaluate_global(const GlobalSearch& g) {
    struct Placement {
      Found found;
      double score = 0.0;
      Rigid3d T_world_local;
    };
    std::vector<Placement> counted;
    const SweepRecord& sweep = sweeps[g.sweep];
    {
      const std::lock_guard<std::mutex> lock(results_mutex);
      for (const GlobalSearch::Outcome& out : g.outcomes) {
        if (out.failed) {
          ++failed_searches;
        } else {
          ++searches;
        }
      }
    }
    std::size_t rejected_here = 0;
    for (std::size_t i = 0; i < g.targets.size(); ++i) {
      const GlobalSearch::Outcome& out = g.outcomes[i];
      if (out.failed) continue;
      const BranchAndBoundMatch3d& m = out.match;
      if (!counts(m) || m.score > (1.0 + options.global_ambiguity_ratio) * g.best_score.load()) {
        ++rejected_here;
        continue;
      }
      const std::size_t t = g.targets[i].submap;
      const Rigid3d T_world_base = graph.pose(submaps[t].graph_node) * m.T_submap_sensor;
      counted.push_back({Found{g.sweep, t, m.T_submap_sensor, true}, m.score, T_world_base * sweep.T_local_base.inverse()});
    }
    {
      const std::lock_guard<std::mutex> lock(results_mutex);
      rejected += rejected_here;
    }
    if (!wants_global_search()) {  // tracking came back meanwhile (a windowed search matched)
      global_candidate.reset();
      return 0;
    }
    if (counted.empty()) {
      global_candidate.reset();  // confirmations must be consecutive
      return 0;
    }
    // Lowest score, ties to the lower submap index (the targets may be in another order).
    const auto best = std::min_element(counted.begin(), counted.end(), [](const Placement& a, const Placement& b) {
      return std::tie(a.score, a.found.submap) < std::tie(b.score, b.found.submap);
    });
    std::vector<Found> agreeing;
    for (const Placement& p : counted) {
      if (placements_agree(p.T_world_local, best->T_world_local, options)) {
        agreeing.push_back(p.found);
      } else if (p.score <= (1.0 + options.global_ambiguity_ratio) * best->score) {
        ++global_ambiguous;
        global_candidate.reset();
        return 0;
      }
    }
    if (global_candidate && placements_agree(global_candidate->T_world_local, best->T_world_local, options)) {
      ++global_candidate->confirmations;
      global_candidate->T_world_local = best->T_world_local;  // the newer one: less odometry since
    } else {
      global_candidate = GlobalCandidate{best->T_world_local, 1, {}};
    }
    std::sort(agreeing.begin(), agreeing.end(), [](const Found& a, const Found& b) { return a.submap < b.submap; });
    global_candidate->matches.insert(global_candidate->matches.end(), agreeing.begin(), agreeing.end());
    if (global_candidate->confirmations < options.global_confirmations) return 0;
    return adopt_global_candidate();
  }

  // The confirmed placement: the local frame is moved there and its matches become loop closures.
  std::size_t adopt_global_candidate() {
    const GlobalCandidate fix = std::move(*global_candidate);
    global_candidate.reset();
    awaiting_first_fix = false;
    searches_without_match = 0;
    ++global_fixes;
    T_world_local = fix.T_world_local;
    for (std::size_t i = first_own_sweep; i < sweeps.size(); ++i) {
      graph.set_pose(sweeps[i].graph_node, T_world_local * sweeps[i].T_local_base);
    }
    if (background) {
      // A solve of the old placement would move the nodes back when it returns: it is discarded.
      if (background->busy()) {
        stale_background_solve = true;
      } else {
        (void)background->take_result();
      }
    }
    for (const Found& f : fix.matches) add_loop_closure(f);
    loop_closures += fix.matches.size();
    return fix.matches.size();
  }

  void add_loop_closure(const Found& f) {
    SweepRecord& sweep = sweeps[f.sweep];
    if (!sweep.matched && f.sweep >= first_own_sweep && localizing()) ++localization_matched_sweeps;
    sweep.matched = true;
    PoseGraphConstraint3d c;
    c.from_node = submaps[f.submap].graph_node;
    c.to_node = sweep.graph_node;
    c.T_from_to = f.T_submap_base;
    c.information = information(options.loop_closure_translation_weight, options.loop_closure_rotation_weight);
    c.kind = PoseGraphConstraintKind3d::kLoopClosure;
    graph.add_constraint(c);
  }

  // A subset of the finished submap's sweeps, evenly spread (centres of equal shares).
  void search_finished_submap(std::size_t submap) {
    const std::vector<std::size_t>& members = submaps[submap].sweeps;
    const std::size_t n = std::min(options.sweeps_per_finished_submap, members.size());
    for (std::size_t k = 0; k < n; ++k) search_sweep(members[(2 * k + 1) * members.size() / (2 * n)]);
  }

  void submit_search(std::size_t sweep_index, std::size_t target, bool wide = false) {
    if (!searched.emplace(sweep_index, target).second) return;
    const SweepRecord& sweep = sweeps[sweep_index];
    const Rigid3d seed = graph.pose(submaps[target].graph_node).inverse() * graph.pose(sweep.graph_node);
    const bool submitted = pool->submit(
        [this, sweep_index, target, seed, wide, points = sweep.matching_points, slot = submaps[target].matcher] {
          search(sweep_index, target, seed, *points, slot, wide);
        });
    if (!submitted) {
      ++dropped_searches;
      searched.erase({sweep_index, target});  // may be tried again by the other trigger
    }
  }

  // Runs on a pool thread; reads only the finished submap, its matcher and the sweep's points.
  // The slot's matcher, built if missing (null if it cannot be built); marks it most recently used
  // and drops the least recently used others beyond the cache size (searches holding one keep it).
  std::shared_ptr<const BranchAndBoundMatcher3d> matcher_for(const std::shared_ptr<MatcherSlot>& slot) {
    std::shared_ptr<const BranchAndBoundMatcher3d> matcher;
    bool built = false;
    {
      const std::lock_guard<std::mutex> lock(slot->mutex);
      if (slot->unusable) return nullptr;
      if (!slot->matcher) {
        try {
          BranchAndBoundMatcher3dOptions on_copy = options.matcher;
          on_copy.map_level = 0;  // the copy starts at the searched level
          slot->matcher = std::make_shared<const BranchAndBoundMatcher3d>(*slot->map, on_copy);
        } catch (const std::invalid_argument&) {
          slot->unusable = true;
          return nullptr;
        }
        slot->memory_bytes = slot->matcher->memory_bytes();
        built = true;
      }
      matcher = slot->matcher;
    }
    std::vector<std::shared_ptr<MatcherSlot>> evicted;
    {
      const std::lock_guard<std::mutex> lock(results_mutex);
      slot->last_use = ++matcher_clock;
      if (built) {
        ++matchers_built;
        matcher_memory_bytes += slot->memory_bytes;
        cached_matchers.push_back(slot);
      }
      while (options.max_cached_matchers > 0 && cached_matchers.size() > options.max_cached_matchers) {
        const auto oldest = std::min_element(cached_matchers.begin(), cached_matchers.end(),
                                             [](const auto& a, const auto& b) { return a->last_use < b->last_use; });
        matcher_memory_bytes -= (*oldest)->memory_bytes;
        evicted.push_back(std::move(*oldest));
        cached_matchers.erase(oldest);
      }
    }
    // After results_mutex is released: a slot mutex and results_mutex are never held together.
    for (const std::shared_ptr<MatcherSlot>& e : evicted) {
      const std::lock_guard<std::mutex> lock(e->mutex);
      e->matcher.reset();
    }
    return matcher;
  }

  void search(std::size_t sweep_index, std::size_t target, const Rigid3d& seed,
              const std::vector<Eigen::Vector3d>& points, const std::shared_ptr<MatcherSlot>& slot, bool wide) {
    if (stopping) return;
    const double start_s = thread_cpu_seconds();
    const std::shared_ptr<const BranchAndBoundMatcher3d> matcher = matcher_for(slot);
    std::optional<Found> found_here;
    bool failed = !matcher;
    bool accepted = false;
    if (matcher) {
      const Result<BranchAndBoundMatch3d> match =
          wide ? matcher->match(points, seed, options.relocalization_window_xy_m, options.matcher.linear_search_window_z_m,
                                options.relocalization_window_deg)
               : matcher->match(points, seed);
      if (!match) {
        failed = true;
      } else {
        accepted = match->accepted;
        found_here = Found{sweep_index, target, match->T_submap_sensor, accepted};
      }
    }
    const double elapsed_s = thread_cpu_seconds() - start_s;
    const std::lock_guard<std::mutex> lock(results_mutex);
    search_cpu_s += elapsed_s;
    if (failed) {
      ++failed_searches;
      return;
    }
    ++searches;
    if (!accepted) ++rejected;
    found.push_back(*found_here);
  }

  // Adds the matches found so far as loop closures, in (sweep, submap) order; returns how many.
  std::size_t collect_found() {
    std::vector<Found> taken;
    {
      const std::lock_guard<std::mutex> lock(results_mutex);
      taken.swap(found);
    }
    std::sort(taken.begin(), taken.end(),
              [](const Found& a, const Found& b) { return std::tie(a.sweep, a.submap) < std::tie(b.sweep, b.submap); });
    std::size_t added = 0;
    for (const Found& f : taken) {
      searches_without_match = f.accepted ? 0 : searches_without_match + 1;
      if (!f.accepted) continue;
      ++added;
      add_loop_closure(f);
    }
    loop_closures += added;
    return added;
  }

  // Synchronous solve, warm-started from the current poses.
  void optimize_now() {
    const Result<PoseGraphSolveSummary3d> solved = graph.optimize();
    if (solved) {
      ++optimizations;
      optimization_s += solved->solve_time_s;
    } else {
      ++failed_optimizations;
    }
    pending_closures = 0;
    if (sweeps.size() > first_own_sweep) {
      T_world_local = graph.pose(sweeps.back().graph_node) * sweeps.back().T_local_base.inverse();
    }
  }

  void take_background_result() {
    if (stale_background_solve) {
      if (background->busy()) return;
      (void)background->take_result();  // solved before a global fix (a failed solve leaves nothing)
      stale_background_solve = false;
      return;
    }
    std::optional<std::vector<Rigid3d>> poses = background->take_result();
    if (!poses) return;
    ++optimizations;
    if (const std::optional<PoseGraphSolveSummary3d> summary = background->last_summary()) {
      optimization_s += summary->solve_time_s;
    }
    const std::size_t solved = std::min(poses->size(), graph.node_count());
    for (std::size_t i = 0; i < solved; ++i) graph.set_pose(i, (*poses)[i]);
    // The correction of the newest solved sweep node re-seeds everything added after the snapshot.
    const auto own_end = sweeps.rend() - static_cast<std::ptrdiff_t>(first_own_sweep);
    const auto newest = std::find_if(sweeps.rbegin(), own_end, [&](const SweepRecord& s) { return s.graph_node < solved; });
    if (newest == own_end) return;
    T_world_local = graph.pose(newest->graph_node) * newest->T_local_base.inverse();
    for (const SweepRecord& s : sweeps) {
      if (s.graph_node >= solved) graph.set_pose(s.graph_node, T_world_local * s.T_local_base);
    }
    for (const SubmapRecord& s : submaps) {
      if (s.graph_node >= solved) graph.set_pose(s.graph_node, T_world_local * s.T_local_submap);
    }
  }

  std::vector<Rigid3d> finish() {
    pool->wait_idle();
    if (background) {
      background->wait_idle();
      take_background_result();
    }
    pending_closures += collect_found();
    pending_closures += collect_global();
    if (loop_closures > 0) optimize_now();  // localisation: this session's closures only
    sweeps_since_solve = 0;
    return trajectory();
  }

  std::vector<Rigid3d> trajectory() const {
    std::vector<Rigid3d> out;
    out.reserve(sweeps.size() - first_own_sweep);
    for (std::size_t i = first_own_sweep; i < sweeps.size(); ++i) out.push_back(graph.pose(sweeps[i].graph_node));
    return out;
  }

  const GlobalSlam3dOptions options;
  BranchAndBoundMatcher3dOptions global_matcher_options;  // on the stored levels (map_level 0)
  PoseGraph3d graph;
  std::unique_ptr<BackgroundPoseGraphOptimizer3d> background;  // null in lockstep
  std::vector<SweepRecord> sweeps;
  std::vector<SubmapRecord> submaps;
  std::map<const Submap3d*, std::size_t> submap_by_pointer;  // active submaps only (erased when they finish and are released)
  std::set<std::pair<std::size_t, std::size_t>> searched;    // (sweep, submap) submitted
  Rigid3d T_world_local;
  std::size_t first_own_sweep = 0;  // localisation: the loaded sweeps come first and are not this session's
  std::size_t loaded_sweeps = 0;
  std::vector<PoseGraphConstraint3d> frozen_constraints;  // localisation: the loaded ones, not in the solves
  std::size_t searches_without_match = 0;  // outcomes taken in order by collect_found()
  std::size_t localization_searched_sweeps = 0;
  std::size_t localization_matched_sweeps = 0;
  std::size_t relocalizations = 0;
  bool awaiting_first_fix = false;  // unknown_initial_pose: no global fix yet
  bool global_in_flight = false;    // a global search submitted and its outcome not yet taken
  std::optional<GlobalCandidate> global_candidate;
  bool stale_background_solve = false;  // the running background solve predates a global fix
  std::size_t global_searches = 0;
  std::size_t global_fixes = 0;
  std::size_t global_ambiguous = 0;
  double last_global_search_wall_s = 0.0;
  std::size_t sweeps_since_solve = 0;
  std::size_t pending_closures = 0;  // added since the last solve request
  std::size_t loop_closures = 0;
  std::size_t finished_submaps = 0;
  std::size_t dropped_searches = 0;
  std::size_t optimizations = 0;
  std::size_t failed_optimizations = 0;  // synchronous ones (the background optimiser counts its own)
  double optimization_s = 0.0;
  std::atomic<bool> stopping = false;
  mutable std::mutex results_mutex;  // guards the members below, written by the workers
  std::vector<Found> found;
  std::vector<std::shared_ptr<GlobalSearch>> global_done;
  double global_search_cpu_s = 0.0;
  std::size_t searches = 0;
  std::size_t rejected = 0;
  std::size_t failed_searches = 0;
  std::size_t matchers_built = 0;
  std::size_t matcher_memory_bytes = 0;  // of the cached ones
  std::vector<std::shared_ptr<MatcherSlot>> cached_matchers;
  std::uint64_t matcher_clock = 0;
  double search_cpu_s = 0.0;
  std::unique_ptr<ConstraintSearchPool> pool;  // last: its workers use the members above
};

GlobalSlam3d::GlobalSlam3d(const GlobalSlam3dOptions& options) : impl_(std::make_unique<Impl>(options)) {}
GlobalSlam3d::~GlobalSlam3d() = default;

std::unique_ptr<GlobalSlam3d> GlobalSlam3d::from_state(GlobalSlam3dState state, const GlobalSlam3dOptions& options) {
  auto slam = std::make_unique<GlobalSlam3d>(options);
  slam->impl_->restore(state);
  return slam;
}

Result<std::unique_ptr<GlobalSlam3d>> GlobalSlam3d::load(const std::filesystem::path& path,
                                                         const GlobalSlam3dOptions& options) {
  Result<GlobalSlam3dState> state = load_global_slam_3d_state(path);
  if (!state) return state.error();
  try {
    return from_state(std::move(*state), options);
  } catch (const std::invalid_argument& e) {
    return Error{path.string() + ": " + e.what()};
  }
}

GlobalSlam3dState GlobalSlam3d::export_state() const { return impl_->export_state(); }

Result<void> GlobalSlam3d::save(const std::filesystem::path& path) const {
  return save_global_slam_3d_state(path, export_state());
}

std::size_t GlobalSlam3d::add_sweep(Time time, const Rigid3d& T_local_base, std::span<const Eigen::Vector3f> points_in_base,
                                    std::span<const std::shared_ptr<const Submap3d>> inserted_into) {
  return impl_->add_sweep(time, T_local_base, points_in_base, inserted_into);
}

Rigid3d GlobalSlam3d::T_world_local() const { return impl_->T_world_local; }

std::vector<Rigid3d> GlobalSlam3d::trajectory() const { return impl_->trajectory(); }

std::vector<Time> GlobalSlam3d::trajectory_stamps() const {
  std::vector<Time> out;
  for (std::size_t i = impl_->first_own_sweep; i < impl_->sweeps.size(); ++i) out.push_back(impl_->sweeps[i].time);
  return out;
}

std::vector<Rigid3d> GlobalSlam3d::finish() { return impl_->finish(); }

const PoseGraph3d& GlobalSlam3d::pose_graph() const { return impl_->graph; }

GlobalSlam3dStatistics GlobalSlam3d::statistics() const {
  const Impl& m = *impl_;
  GlobalSlam3dStatistics s;
  s.sweeps = m.sweeps.size();
  s.submaps = m.submaps.size();
  s.finished_submaps = m.finished_submaps;
  s.accepted = m.loop_closures;
  s.dropped_searches = m.dropped_searches;
  s.optimizations = m.optimizations;
  s.failed_optimizations = m.failed_optimizations + (m.background ? m.background->failed_count() : 0);
  s.optimization_s = m.optimization_s;
  s.loaded_sweeps = m.loaded_sweeps;
  if (m.localizing()) s.localization_sweeps = m.sweeps.size() - m.first_own_sweep;
  s.localization_searched_sweeps = m.localization_searched_sweeps;
  s.localization_matched_sweeps = m.localization_matched_sweeps;
  s.relocalizations = m.relocalizations;
  s.global_searches = m.global_searches;
  s.global_fixes = m.global_fixes;
  s.global_ambiguous = m.global_ambiguous;
  s.last_global_search_wall_s = m.last_global_search_wall_s;
  const std::lock_guard<std::mutex> lock(m.results_mutex);
  s.global_search_cpu_s = m.global_search_cpu_s;
  s.searches = m.searches;
  s.rejected = m.rejected;
  s.failed_searches = m.failed_searches;
  s.matchers_built = m.matchers_built;
  s.matcher_memory_bytes = m.matcher_memory_bytes;
  s.search_cpu_s = m.search_cpu_s;
  return s;
}

}  // namespace cairn::mapping
