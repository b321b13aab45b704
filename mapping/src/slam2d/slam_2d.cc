#include "cairn/mapping/slam2d/slam_2d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <tuple>

#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"
#include "cairn/mapping/constraint_search/constraint_search_pool.h"
#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_2d.h"
#include "cairn/mapping/pose_graph/pose_graph_2d.h"

namespace cairn::mapping {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Eigen::Matrix3d information(double sigma_m, double sigma_deg) {
  const double st = 1.0 / (sigma_m * sigma_m);
  const double sr = 1.0 / ((sigma_deg * kDegToRad) * (sigma_deg * kDegToRad));
  return Eigen::Vector3d(st, st, sr).asDiagonal();
}

PoseGraph2dOptions graph_options(const LoopClosure2dOptions& o) {
  PoseGraph2dOptions g;
  g.huber_scale = o.huber_scale;
  g.max_iterations = o.optimizer_iterations;
  return g;
}

// Mean over the points of min(|Phi|, tau) on `grid` (bilinear; unknown counts tau).
double mean_abs_tsdf(const TsdfGrid2d& grid, std::span<const Eigen::Vector2d> points, const Rigid2d& T_grid_sensor) {
  if (points.empty()) return grid.truncation_distance_m();
  const double tau = grid.truncation_distance_m();
  double sum = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const std::optional<TsdfSample2d> s = grid.interpolate(T_grid_sensor * p);
    sum += s ? std::min(std::fabs(s->sdf_m), tau) : tau;
  }
  return sum / static_cast<double>(points.size());
}

CellBox2d to_cell_box(const Eigen::AlignedBox2i& box) {
  CellBox2d out;
  out.min = box.min();
  out.max = box.max();
  return out;
}

}  // namespace

struct Slam2d::Impl {
  struct ScanRecord {
    Rigid2d T_local_sensor;
    Rigid2d odometry;
    std::optional<std::size_t> node_scan;  // index into node_scans
    std::optional<std::size_t> anchor;     // last node scan at or before this scan
    Rigid2d T_anchor_scan;
  };
  struct NodeScan {
    std::size_t graph_node = 0;
    std::size_t scan = 0;
    std::shared_ptr<const std::vector<Eigen::Vector2d>> points;  // shared with search jobs
    Rigid2d T_local_sensor;
  };
  struct Candidate {
    std::size_t node_scan = 0;
    Rigid2d T_target_sensor_seed;
    std::shared_ptr<const std::vector<Eigen::Vector2d>> points;
  };
  struct SubmapRecord {
    std::size_t graph_node = 0;
    std::vector<std::size_t> node_scans;
    bool finished = false;
  };
  struct Found {
    std::size_t submap = 0;
    std::size_t node_scan = 0;
    Rigid2d T_submap_sensor;
  };

  explicit Impl(const Slam2dOptions& o)
      : options(o), local(o.local), graph(graph_options(o.loop_closure)) {
    if (o.loop_closure.enabled) {
      ConstraintSearchPoolOptions pool_options;
      pool_options.num_threads = static_cast<int>(o.loop_closure.threads);
      pool_options.max_queued_jobs = 1U << 20;  // never drop a search
      pool = std::make_unique<ConstraintSearchPool>(pool_options);
      if (!o.loop_closure.deterministic) background = std::make_unique<BackgroundPoseGraphOptimizer2d>();
    }
    bnb.linear_search_window_m = o.loop_closure.linear_search_window_m;
    bnb.angular_search_window_deg = o.loop_closure.angular_search_window_deg;
    bnb.angular_step_deg = o.loop_closure.angular_step_deg;
    bnb.depth = o.loop_closure.depth;
    bnb.max_mean_abs_tsdf_m = o.loop_closure.max_mean_abs_tsdf_m;
    bnb.min_overlap_fraction = o.loop_closure.min_overlap_fraction;
    bnb.refine = true;
    refiner_options = o.local.fine_matcher;
  }

  ~Impl() {
    if (pool) pool->shutdown();
  }

  std::size_t add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
    take_background_result();
    LocalScanResult2d r = local.add_scan(scan, odometry_pose);
    ScanRecord record;
    record.T_local_sensor = r.T_local_sensor;
    record.odometry = odometry_pose;
    const std::size_t index = scans.size();
    if (r.inserted) {
      for (const SubmapInsertion2d& insertion : r.insertions) {
        while (submap_records.size() <= insertion.submap) {
          const Submap2d& s = *local.submaps()[submap_records.size()];
          SubmapRecord sr;
          sr.graph_node = graph.add_node(PoseGraphNodeKind2d::kSubmap, T_global_local * s.T_local_submap());
          submap_records.push_back(sr);
        }
      }
      NodeScan node;
      node.graph_node = graph.add_node(PoseGraphNodeKind2d::kScan, T_global_local * r.T_local_sensor);
      node.scan = index;
      node.points = std::make_shared<const std::vector<Eigen::Vector2d>>(std::move(r.points_in_sensor));
      node.T_local_sensor = r.T_local_sensor;
      const std::size_t node_index = node_scans.size();
      for (const SubmapInsertion2d& insertion : r.insertions) {
        PoseGraphConstraint2d c;
        c.from_node = submap_records[insertion.submap].graph_node;
        c.to_node = node.graph_node;
        c.T_from_to = insertion.T_submap_sensor;
        c.information = information(options.weights.local_translation_sigma_m, options.weights.local_rotation_sigma_deg);
        c.kind = PoseGraphConstraintKind2d::kLocalMatch;
        graph.add_constraint(c);
        submap_records[insertion.submap].node_scans.push_back(node_index);
      }
      if (!node_scans.empty()) {
        const NodeScan& previous = node_scans.back();
        PoseGraphConstraint2d c;
        c.from_node = previous.graph_node;
        c.to_node = node.graph_node;
        c.T_from_to = scans[previous.scan].odometry.inverse() * odometry_pose;
        c.information =
            information(options.weights.odometry_translation_sigma_m, options.weights.odometry_rotation_sigma_deg);
        c.kind = PoseGraphConstraintKind2d::kOdometry;
        graph.add_constraint(c);
      }
      node_scans.push_back(std::move(node));
      record.node_scan = node_index;
      record.anchor = node_index;
    } else if (!node_scans.empty()) {
      record.anchor = node_scans.size() - 1;
      record.T_anchor_scan = node_scans.back().T_local_sensor.inverse() * r.T_local_sensor;
    }
    scans.push_back(record);
    for (const std::size_t finished : r.finished_submaps) on_submap_finished(finished);
    return index;
  }

  void on_submap_finished(std::size_t submap) {
    submap_records[submap].finished = true;
    ++finished_count;
    if (!pool) return;
    schedule_searches(submap);
    if (options.loop_closure.deterministic) {
      // Wait for the searches only at solve points, so they run while the next scans are matched; the
      // points depend on node counts alone and the results are taken in a fixed order (reproducible).
      if (!solve_point_reached()) return;
      pool->wait_idle();
      pending_closures += collect_found();
      if (pending_closures > 0) optimize_now();
      nodes_at_last_optimization = node_scans.size();
    } else {
      pending_closures += collect_found();
      if (optimization_due()) {
        background->request_optimization(graph);
        mark_optimized();
      }
    }
  }

  bool solve_point_reached() const {
    const std::size_t every = options.loop_closure.optimize_every_n_nodes;
    return every == 0 || node_scans.size() - nodes_at_last_optimization >= every;
  }

  // New closures wait, and enough scan nodes were added since the last solve.
  bool optimization_due() const { return pending_closures > 0 && solve_point_reached(); }

  void mark_optimized() {
    pending_closures = 0;
    nodes_at_last_optimization = node_scans.size();
  }

  // Jobs: a subset of the finished submap's scans against the nearest other finished submaps whose
  // current estimated pose lies within the search radius of a chosen scan.
  void schedule_searches(std::size_t submap) {
    const LoopClosure2dOptions& lc = options.loop_closure;
    const SubmapRecord& record = submap_records[submap];
    std::vector<std::size_t> chosen;
    for (std::size_t k = 0; k < record.node_scans.size(); k += lc.scan_stride) chosen.push_back(record.node_scans[k]);
    struct TargetJob {
      double distance_m = 0.0;  // from the target's origin to its nearest chosen scan
      std::size_t target = 0;
      std::vector<Candidate> candidates;
      bool connected = false;   // narrow window (see LoopClosure2dOptions::connected_*)
    };
    const std::size_t first_node = record.node_scans.empty() ? 0 : record.node_scans.front();
    const bool narrowing = lc.connected_linear_search_window_m > 0.0 || lc.connected_angular_search_window_deg > 0.0;
    std::vector<TargetJob> jobs;
    for (std::size_t target = 0; target < submap_records.size(); ++target) {
      if (!submap_records[target].finished || target == submap) continue;
      const std::size_t separation = target > submap ? target - submap : submap - target;
      if (separation < lc.min_submap_separation) continue;
      const Rigid2d T_global_target = graph.pose(submap_records[target].graph_node);
      TargetJob job;
      job.target = target;
      job.distance_m = std::numeric_limits<double>::infinity();
      for (const std::size_t n : chosen) {
        const Rigid2d T_global_sensor = graph.pose(node_scans[n].graph_node);
        const double d = (T_global_sensor.translation() - T_global_target.translation()).norm();
        if (d > lc.search_radius_m) continue;
        job.distance_m = std::min(job.distance_m, d);
        job.candidates.push_back({n, T_global_target.inverse() * T_global_sensor, node_scans[n].points});
      }
      if (job.candidates.empty()) continue;
      if (narrowing && target < newest_closure_node.size() && newest_closure_node[target]) {
        job.connected = *newest_closure_node[target] + lc.connected_lookback_nodes >= first_node;
      }
      jobs.push_back(std::move(job));
    }
    if (lc.max_candidate_submaps > 0 && jobs.size() > lc.max_candidate_submaps) {
      std::stable_sort(jobs.begin(), jobs.end(),
                       [](const TargetJob& a, const TargetJob& b) { return a.distance_m < b.distance_m; });
      jobs.resize(lc.max_candidate_submaps);
    }
    for (TargetJob& job : jobs) {
      const Submap2d* target_submap = local.submaps()[job.target].get();
      double linear_m = lc.linear_search_window_m;
      double angular_deg = lc.angular_search_window_deg;
      if (job.connected) {
        if (lc.connected_linear_search_window_m > 0.0) linear_m = std::min(linear_m, lc.connected_linear_search_window_m);
        if (lc.connected_angular_search_window_deg > 0.0) {
          angular_deg = std::min(angular_deg, lc.connected_angular_search_window_deg);
        }
      }
      pool->submit([this, target = job.target, target_submap, candidates = std::move(job.candidates), linear_m,
                    angular_deg, connected = job.connected] {
        search(target, *target_submap, candidates, linear_m, angular_deg, connected);
      });
    }
  }

  // The target's matcher from the cache, built on a miss (outside the lock: two workers may build the
  // same one at once; the second insert is dropped). Null if the submap has no known cells.
  std::shared_ptr<const BranchAndBoundMatcher2d> matcher_for(std::size_t target, const Submap2d& submap) {
    {
      const std::lock_guard<std::mutex> lock(cache_mutex);
      const auto it = matcher_cache.find(target);
      if (it != matcher_cache.end()) {
        it->second.last_use = ++cache_clock;
        return it->second.matcher;
      }
    }
    if (submap.coarse_cell_bounds().isEmpty()) return nullptr;
    std::shared_ptr<const BranchAndBoundMatcher2d> built;
    try {
      built = std::make_shared<const BranchAndBoundMatcher2d>(submap.coarse(), to_cell_box(submap.coarse_cell_bounds()),
                                                              bnb);
    } catch (const std::invalid_argument&) {
      return nullptr;  // a submap without known cells cannot constrain anything
    }
    const std::lock_guard<std::mutex> lock(cache_mutex);
    ++matchers_built;
    const auto [it, inserted] = matcher_cache.try_emplace(target, CachedMatcher{built, ++cache_clock});
    if (!inserted) return it->second.matcher;
    while (matcher_cache.size() > options.loop_closure.max_cached_matchers) {
      auto oldest = matcher_cache.begin();
      for (auto i = matcher_cache.begin(); i != matcher_cache.end(); ++i) {
        if (i->second.last_use < oldest->second.last_use) oldest = i;
      }
      matcher_cache.erase(oldest);  // jobs still holding it keep it alive
    }
    return built;
  }

  // Runs on a pool thread: reads only finished submaps and node-scan points (both immutable).
  void search(std::size_t target, const Submap2d& submap, const std::vector<Candidate>& candidates,
              double linear_window_m, double angular_window_deg, bool connected) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<Found> found_here;
    std::size_t searched = 0;
    if (const std::shared_ptr<const BranchAndBoundMatcher2d> matcher = matcher_for(target, submap)) {
      const TsdfScanMatcher2d refiner(refiner_options);
      const std::size_t enough = options.loop_closure.max_matches_per_submap_pair;
      for (const Candidate& candidate : candidates) {
        if (enough > 0 && found_here.size() >= enough) break;
        ++searched;
        const std::vector<Eigen::Vector2d>& points = *candidate.points;
        Result<BranchAndBoundMatch2d> m =
            matcher->match(points, candidate.T_target_sensor_seed, linear_window_m, angular_window_deg);
        if (!m || !m->accepted) continue;
        Rigid2d pose = m->T_submap_sensor;
        if (Result<TsdfScanMatch2d> fine = refiner.match(submap.fine(), points, pose)) pose = fine->T_map_sensor;
        if (mean_abs_tsdf(submap.fine(), points, pose) > options.loop_closure.max_refined_mean_abs_tsdf_m) continue;
        found_here.push_back({target, candidate.node_scan, pose});
      }
    }
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::lock_guard<std::mutex> lock(found_mutex);
    found.insert(found.end(), found_here.begin(), found_here.end());
    search_time_s += elapsed_s;
    search_jobs += searched;
    if (connected) connected_search_jobs += searched;
  }

  // Moves searched matches into the graph in a fixed order; returns how many.
  std::size_t collect_found() {
    std::vector<Found> taken;
    {
      const std::lock_guard<std::mutex> lock(found_mutex);
      taken.swap(found);
    }
    std::sort(taken.begin(), taken.end(), [](const Found& a, const Found& b) {
      return std::tie(a.submap, a.node_scan) < std::tie(b.submap, b.node_scan);
    });
    for (const Found& f : taken) {
      if (newest_closure_node.size() <= f.submap) newest_closure_node.resize(f.submap + 1);
      std::optional<std::size_t>& newest = newest_closure_node[f.submap];
      newest = newest ? std::max(*newest, f.node_scan) : f.node_scan;
      PoseGraphConstraint2d c;
      c.from_node = submap_records[f.submap].graph_node;
      c.to_node = node_scans[f.node_scan].graph_node;
      c.T_from_to = f.T_submap_sensor;
      c.information = information(options.weights.loop_translation_sigma_m, options.weights.loop_rotation_sigma_deg);
      c.kind = PoseGraphConstraintKind2d::kLoopClosure;
      graph.add_constraint(c);
    }
    loop_closures += taken.size();
    return taken.size();
  }

  // Warm start: the graph solves from its current poses (new nodes seeded with the last correction).
  void optimize_now() {
    const Result<PoseGraphSolveSummary2d> solved = graph.optimize();
    if (solved.ok()) {
      ++optimizations;
      optimization_time_s += solved->solve_time_s;
    }
    mark_optimized();
    update_correction();
  }

  void take_background_result() {
    if (!background) return;
    std::optional<std::vector<Rigid2d>> poses = background->take_result();
    if (!poses) return;
    ++optimizations;
    if (const std::optional<PoseGraphSolveSummary2d> summary = background->last_summary()) {
      optimization_time_s += summary->solve_time_s;
    }
    const std::size_t solved = std::min(poses->size(), graph.node_count());
    for (std::size_t i = 0; i < solved; ++i) graph.set_pose(i, (*poses)[i]);
    // Re-seed nodes added after the snapshot with the correction of the last solved scan node.
    std::optional<Rigid2d> correction;
    for (const NodeScan& n : node_scans) {
      if (n.graph_node < solved) correction = graph.pose(n.graph_node) * n.T_local_sensor.inverse();
    }
    if (!correction) return;
    T_global_local = *correction;
    for (const NodeScan& n : node_scans) {
      if (n.graph_node >= solved) graph.set_pose(n.graph_node, T_global_local * n.T_local_sensor);
    }
    for (std::size_t s = 0; s < submap_records.size(); ++s) {
      if (submap_records[s].graph_node >= solved) {
        graph.set_pose(submap_records[s].graph_node, T_global_local * local.submaps()[s]->T_local_submap());
      }
    }
  }

  void update_correction() {
    if (node_scans.empty()) return;
    const NodeScan& last = node_scans.back();
    T_global_local = graph.pose(last.graph_node) * last.T_local_sensor.inverse();
  }

  void finish() {
    if (!pool) return;
    pool->wait_idle();
    if (background) {
      background->wait_idle();
      take_background_result();
    }
    collect_found();
    if (loop_closures > 0) optimize_now();
  }

  std::vector<Rigid2d> trajectory() const {
    std::vector<Rigid2d> out;
    out.reserve(scans.size());
    for (const ScanRecord& s : scans) {
      if (s.anchor) {
        out.push_back(graph.pose(node_scans[*s.anchor].graph_node) * s.T_anchor_scan);
      } else {
        out.push_back(T_global_local * s.T_local_sensor);
      }
    }
    return out;
  }

  Slam2dOptions options;
  LocalSlam2d local;
  PoseGraph2d graph;
  BranchAndBoundMatcher2dOptions bnb;
  TsdfScanMatcher2dOptions refiner_options;
  std::unique_ptr<ConstraintSearchPool> pool;
  std::unique_ptr<BackgroundPoseGraphOptimizer2d> background;
  std::vector<ScanRecord> scans;
  std::vector<NodeScan> node_scans;
  std::vector<SubmapRecord> submap_records;
  Rigid2d T_global_local;
  std::mutex found_mutex;
  std::vector<Found> found;  // and the three below
  double search_time_s = 0.0;
  std::size_t search_jobs = 0;
  std::size_t connected_search_jobs = 0;
  // Per target submap: the newest scan node with an accepted (collected) closure to it.
  std::vector<std::optional<std::size_t>> newest_closure_node;
  struct CachedMatcher {
    std::shared_ptr<const BranchAndBoundMatcher2d> matcher;
    std::uint64_t last_use = 0;
  };
  std::mutex cache_mutex;  // guards the three members below
  std::map<std::size_t, CachedMatcher> matcher_cache;
  std::uint64_t cache_clock = 0;
  std::size_t matchers_built = 0;
  std::size_t pending_closures = 0;  // added since the last optimisation
  std::size_t nodes_at_last_optimization = 0;  // (lockstep: at the last solve point)
  double optimization_time_s = 0.0;
  std::size_t finished_count = 0;
  std::size_t loop_closures = 0;
  std::size_t optimizations = 0;
};

Slam2d::Slam2d(const Slam2dOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Slam2d::~Slam2d() = default;

std::size_t Slam2d::add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
  return impl_->add_scan(scan, odometry_pose);
}

void Slam2d::finish() { impl_->finish(); }

std::vector<Rigid2d> Slam2d::trajectory() const { return impl_->trajectory(); }

std::vector<SubmapView2d> Slam2d::submaps() const {
  std::vector<SubmapView2d> out;
  for (std::size_t s = 0; s < impl_->submap_records.size(); ++s) {
    out.push_back({impl_->local.submaps()[s].get(), impl_->graph.pose(impl_->submap_records[s].graph_node)});
  }
  return out;
}

Slam2dStatistics Slam2d::statistics() const {
  Slam2dStatistics s;
  s.scans = impl_->local.scans();
  s.matched_scans = impl_->local.matched_scans();
  s.scan_nodes = impl_->node_scans.size();
  s.submaps = impl_->submap_records.size();
  s.finished_submaps = impl_->finished_count;
  s.loop_closures = impl_->loop_closures;
  s.optimizations = impl_->optimizations;
  {
    const std::lock_guard<std::mutex> lock(impl_->cache_mutex);
    s.matchers_built = impl_->matchers_built;
  }
  {
    const std::lock_guard<std::mutex> lock(impl_->found_mutex);
    s.search_time_s = impl_->search_time_s;
    s.search_jobs = impl_->search_jobs;
    s.connected_search_jobs = impl_->connected_search_jobs;
  }
  s.local_matching_time_s = impl_->local.matching_time_s();
  s.local_insertion_time_s = impl_->local.insertion_time_s();
  s.optimization_time_s = impl_->optimization_time_s;
  return s;
}

}  // namespace cairn::mapping
