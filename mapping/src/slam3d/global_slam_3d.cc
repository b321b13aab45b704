#include "cairn/mapping/slam3d/global_slam_3d.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <map>
#include <mutex>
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
    if (m.map_state == SubmapMapState3d::kStored) {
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
  return o;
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
    bool saved_active = false;  // loaded as an active submap without a map: the producer may pass it again
  };
  // A search's outcome; rejected ones only feed the relocalisation streak.
  struct Found {
    std::size_t sweep = 0;
    std::size_t submap = 0;
    Rigid3d T_submap_base;
    bool accepted = false;
  };

  explicit Impl(const GlobalSlam3dOptions& o) : options(validated(o)), graph(o.pose_graph) {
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
      if (m.map_state == SubmapMapState3d::kActive) {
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
    for (const SubmapRecord& m : submaps) {
      if (m.matcher && m.matcher->map) {
        for (int i = 0; i < m.matcher->map->level_count(); ++i) {
          const TsdfGrid3d& level = m.matcher->map->level(i);
          s.levels.push_back({level.resolution_m(), level.truncation_distance_m()});
        }
        break;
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
    for (const SubmapRecord& in : submaps) {
      GlobalSlam3dState::Submap m;
      m.T_local_submap = in.T_local_submap;
      m.graph_node = in.graph_node;
      m.sweeps = in.sweeps;
      if (in.matcher) {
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
      search_sweep(index);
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
      if (pending_closures > 0) optimize_now();
      return;
    }
    if (pending_closures == 0) return;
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
  const std::lock_guard<std::mutex> lock(m.results_mutex);
  s.searches = m.searches;
  s.rejected = m.rejected;
  s.failed_searches = m.failed_searches;
  s.matchers_built = m.matchers_built;
  s.matcher_memory_bytes = m.matcher_memory_bytes;
  s.search_cpu_s = m.search_cpu_s;
  return s;
}

}  // namespace cairn::mapping
