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
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"
#include "cairn/mapping/constraint_search/constraint_search_pool.h"
#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_2d.h"
#include "cairn/mapping/pose_graph/pose_graph_2d.h"
#include "cairn/mapping/slam2d/loop_search_window_2d.h"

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
    Time stamp;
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
    // Localisation runs no loop-closure search: its matchers use the relocalisation threshold.
    if (o.mode == Slam2dMode::kLocalization) bnb.max_mean_abs_tsdf_m = o.localization.relocalization_max_mean_abs_tsdf_m;
    bnb.refine = true;
    refiner_options = o.local.fine_matcher;
  }

  ~Impl() {
    if (pool) pool->shutdown();
  }

  // --- Localisation mode ---------------------------------------------------------------------------

  // Loaded submaps nearest to `position` (all of them when nullopt), at most `limit` (0 = all).
  std::vector<std::size_t> nearest_loaded_submaps(const std::optional<Eigen::Vector2d>& position, std::size_t limit) const {
    std::vector<std::pair<double, std::size_t>> by_distance;
    for (std::size_t s = 0; s < submap_records.size(); ++s) {
      if (local.submaps()[s]->coarse_cell_bounds().isEmpty()) continue;
      const double d = position ? (graph.pose(submap_records[s].graph_node).translation() - *position).norm() : 0.0;
      by_distance.emplace_back(d, s);
    }
    std::stable_sort(by_distance.begin(), by_distance.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    if (limit > 0 && by_distance.size() > limit) by_distance.resize(limit);
    std::vector<std::size_t> out;
    for (const auto& [d, s] : by_distance) out.push_back(s);
    return out;
  }

  // Continuous coarse + fine match against the candidates; the best pose if its fine-grid score passes.
  std::optional<Rigid2d> track(const std::vector<Eigen::Vector2d>& points, const Rigid2d& predicted,
                               const std::vector<std::size_t>& candidates) const {
    const TsdfScanMatcher2d coarse(options.local.coarse_matcher);
    const TsdfScanMatcher2d fine(options.local.fine_matcher);
    std::optional<Rigid2d> best;
    double best_score = options.localization.max_mean_abs_tsdf_m;
    for (const std::size_t s : candidates) {
      const Submap2d& submap = *local.submaps()[s];
      const Rigid2d T_global_submap = graph.pose(submap_records[s].graph_node);
      Rigid2d T_submap_sensor = T_global_submap.inverse() * predicted;
      if (Result<TsdfScanMatch2d> m = coarse.match(submap.coarse(), points, T_submap_sensor)) T_submap_sensor = m->T_map_sensor;
      if (Result<TsdfScanMatch2d> m = fine.match(submap.fine(), points, T_submap_sensor)) T_submap_sensor = m->T_map_sensor;
      const double score = mean_abs_tsdf(submap.fine(), points, T_submap_sensor);
      if (score <= best_score) {
        best_score = score;
        best = T_global_submap * T_submap_sensor;
      }
    }
    return best;
  }

  // Branch and bound against the candidates (windowed around `predicted`, or each submap's full extent).
  std::optional<Rigid2d> relocalize(const std::vector<Eigen::Vector2d>& points, const std::optional<Rigid2d>& predicted,
                                    const std::vector<std::size_t>& candidates) {
    const TsdfScanMatcher2d refiner(refiner_options);
    std::optional<Rigid2d> best;
    double best_score = options.loop_closure.max_refined_mean_abs_tsdf_m;
    for (const std::size_t s : candidates) {
      const Submap2d& submap = *local.submaps()[s];
      const std::shared_ptr<const BranchAndBoundMatcher2d> matcher = matcher_for(s, submap);
      if (!matcher) continue;
      const Rigid2d T_global_submap = graph.pose(submap_records[s].graph_node);
      Result<BranchAndBoundMatch2d> m =
          predicted ? matcher->match(points, T_global_submap.inverse() * *predicted,
                                     options.loop_closure.linear_search_window_m,
                                     options.loop_closure.angular_search_window_deg)
                    : matcher->match_full_submap(points);
      if (!m || !m->accepted) continue;
      Rigid2d pose = m->T_submap_sensor;
      if (Result<TsdfScanMatch2d> f = refiner.match(submap.fine(), points, pose)) pose = f->T_map_sensor;
      const double score = mean_abs_tsdf(submap.fine(), points, pose);
      if (score <= best_score) {
        best_score = score;
        best = T_global_submap * pose;
      }
    }
    return best;
  }

  std::size_t localize_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
    const std::vector<Eigen::Vector2d> points = LocalSlam2d::voxel_filter(
        LocalSlam2d::valid_points(scan, options.local.min_range_m, options.local.max_range_m), options.local.voxel_filter_m);
    std::optional<Rigid2d> predicted;
    if (loc_pose && loc_last_odometry) {
      predicted = *loc_pose * (loc_last_odometry->inverse() * odometry_pose);
    } else if (loc_pose) {
      predicted = loc_pose;
    }
    loc_last_odometry = odometry_pose;
    std::optional<Rigid2d> pose;
    if (!points.empty()) {
      const std::size_t limit = options.localization.candidate_submaps;
      if (loc_tracking && predicted) pose = track(points, *predicted, nearest_loaded_submaps(predicted->translation(), limit));
      if (!pose) {
        const std::optional<Rigid2d> around = predicted ? predicted : loc_initial_guess;
        pose = relocalize(points, around,
                          around ? nearest_loaded_submaps(around->translation(), limit) : nearest_loaded_submaps({}, 0));
        if (pose) ++loc_relocalizations;
      }
    }
    loc_tracking = pose.has_value();
    if (pose) ++loc_localized;
    loc_pose = pose ? pose : predicted ? predicted : loc_initial_guess;
    if (!loc_pose) loc_pose = Rigid2d::identity();
    loc_trajectory.push_back(*loc_pose);
    loc_stamps.push_back(scan.stamp);
    return loc_trajectory.size() - 1;
  }

  bool localizing() const { return options.mode == Slam2dMode::kLocalization; }

  std::size_t add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
    if (localizing()) return localize_scan(scan, odometry_pose);
    take_background_result();
    LocalScanResult2d r = local.add_scan(scan, odometry_pose);
    ScanRecord record;
    record.stamp = scan.stamp;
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

  // Path length from `from` to every submap through the graph (loop_search_window_2d.h): the
  // submaps' origins, and a pair for every loop closure between a submap and a scan node's submaps.
  std::vector<double> graph_path_lengths(std::size_t from) const {
    std::vector<Eigen::Vector2d> origins;
    std::map<std::size_t, std::size_t> submap_of_node;
    std::map<std::size_t, std::vector<std::size_t>> submaps_of_scan_node;
    for (std::size_t s = 0; s < submap_records.size(); ++s) {
      origins.push_back(local.submaps()[s]->T_local_submap().translation());
      submap_of_node[submap_records[s].graph_node] = s;
      for (const std::size_t k : submap_records[s].node_scans) submaps_of_scan_node[node_scans[k].graph_node].push_back(s);
    }
    std::vector<std::pair<std::size_t, std::size_t>> closed;
    for (const PoseGraphConstraint2d& c : graph.constraints()) {
      if (c.kind != PoseGraphConstraintKind2d::kLoopClosure) continue;
      const auto a = submap_of_node.find(c.from_node);
      const auto b = submaps_of_scan_node.find(c.to_node);
      if (a == submap_of_node.end() || b == submaps_of_scan_node.end()) continue;
      for (const std::size_t t : b->second) closed.emplace_back(a->second, t);
    }
    return submap_path_lengths(origins, closed, from);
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
    const bool by_path = lc.window_growth_per_m > 0.0 || lc.angular_window_growth_deg_per_m > 0.0;
    const std::vector<double> path_m = by_path ? graph_path_lengths(submap) : std::vector<double>{};
    for (TargetJob& job : jobs) {
      const Submap2d* target_submap = local.submaps()[job.target].get();
      double linear_m = lc.linear_search_window_m;
      double angular_deg = lc.angular_search_window_deg;
      if (by_path) {
        const LoopSearchWindow2d window = loop_search_window(lc, path_m[job.target]);
        linear_m = window.linear_m;
        angular_deg = window.angular_deg;
      }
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
    if (!pool || localizing()) return;
    pool->wait_idle();
    if (background) {
      background->wait_idle();
      take_background_result();
    }
    collect_found();
    if (loop_closures > 0) optimize_now();
  }

  std::vector<Rigid2d> trajectory() const {
    if (localizing()) return loc_trajectory;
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
  // Localisation mode.
  std::optional<Rigid2d> loc_initial_guess;
  std::optional<Rigid2d> loc_pose;  // of the last scan
  std::optional<Rigid2d> loc_last_odometry;
  bool loc_tracking = false;        // the last scan was localised
  std::vector<Rigid2d> loc_trajectory;
  std::vector<Time> loc_stamps;
  std::size_t loc_localized = 0;
  std::size_t loc_relocalizations = 0;
};

namespace {

// Why a state cannot be restored, or nullopt.
std::optional<std::string> check_state(const Slam2dOptions& o, const Slam2dState& s) {
  const Submap2dOptions& g = o.local.submaps;
  if (s.fine_resolution_m != g.fine_resolution_m || s.coarse_resolution_m != g.coarse_resolution_m ||
      s.truncation_cells != g.truncation_cells || s.insertions_per_submap != g.insertions_per_submap) {
    return "map geometry (resolutions " + std::to_string(s.fine_resolution_m) + "/" +
           std::to_string(s.coarse_resolution_m) + " m, truncation " + std::to_string(s.truncation_cells) +
           " cells, " + std::to_string(s.insertions_per_submap) +
           " insertions per submap) differs from the options' (submaps.* keys)";
  }
  const std::size_t nodes = s.graph_nodes.size();
  for (const std::size_t a : s.local.active_submaps) {
    if (a >= s.submaps.size()) return "local.active_submaps: index out of range";
  }
  for (const SubmapState2d& m : s.submaps) {
    if (m.insertions > s.insertions_per_submap) return "submap.insertions: more than insertions_per_submap";
  }
  for (const Slam2dState::Scan& scan : s.scans) {
    if ((scan.node_scan && *scan.node_scan >= s.node_scans.size()) || (scan.anchor && *scan.anchor >= s.node_scans.size())) {
      return "scan.node_scan/anchor: index out of range";
    }
  }
  for (const Slam2dState::NodeScan& n : s.node_scans) {
    if (n.graph_node >= nodes || n.scan >= s.scans.size()) return "node_scan: index out of range";
  }
  if (s.submap_records.size() > s.submaps.size()) return "submap_records: more records than submaps";
  for (const Slam2dState::SubmapRecord& m : s.submap_records) {
    if (m.graph_node >= nodes) return "submap_record.graph_node: index out of range";
    for (const std::size_t n : m.node_scans) {
      if (n >= s.node_scans.size()) return "submap_record.node_scans: index out of range";
    }
  }
  for (const PoseGraphConstraint2d& c : s.constraints) {
    if (c.from_node >= nodes || c.to_node >= nodes) return "constraint: node index out of range";
  }
  for (const Slam2dState::Match& m : s.pending_matches) {
    if (m.submap >= s.submap_records.size() || m.node_scan >= s.node_scans.size()) {
      return "pending_match: index out of range";
    }
  }
  if (s.nodes_at_last_optimization > s.node_scans.size()) return "nodes_at_last_optimization: out of range";
  return std::nullopt;
}

}  // namespace

Slam2d::Slam2d(const Slam2dOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Slam2d::~Slam2d() = default;

std::size_t Slam2d::add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
  return impl_->add_scan(scan, odometry_pose);
}

void Slam2d::finish() { impl_->finish(); }

void Slam2d::set_initial_pose(const Rigid2d& T_global_sensor) { impl_->loc_initial_guess = T_global_sensor; }

std::vector<Rigid2d> Slam2d::trajectory() const { return impl_->trajectory(); }

std::vector<Time> Slam2d::trajectory_stamps() const {
  if (impl_->localizing()) return impl_->loc_stamps;
  std::vector<Time> out;
  out.reserve(impl_->scans.size());
  for (const Impl::ScanRecord& s : impl_->scans) out.push_back(s.stamp);
  return out;
}

Slam2dState Slam2d::export_state() {
  Impl& m = *impl_;
  if (m.pool) m.pool->wait_idle();
  if (m.background) {
    m.background->wait_idle();
    m.take_background_result();
  }
  Slam2dState s;
  const Submap2dOptions& g = m.options.local.submaps;
  s.fine_resolution_m = g.fine_resolution_m;
  s.coarse_resolution_m = g.coarse_resolution_m;
  s.truncation_cells = g.truncation_cells;
  s.insertions_per_submap = g.insertions_per_submap;
  s.local = m.local.export_state();
  for (const std::unique_ptr<Submap2d>& submap : m.local.submaps()) {
    SubmapState2d out;
    out.T_local_submap = submap->T_local_submap();
    out.insertions = submap->insertion_count();
    out.fine_bounds = submap->fine_cell_bounds();
    out.coarse_bounds = submap->coarse_cell_bounds();
    out.fine_blocks = export_tsdf_blocks(submap->fine());
    out.coarse_blocks = export_tsdf_blocks(submap->coarse());
    s.submaps.push_back(std::move(out));
  }
  for (const Impl::ScanRecord& r : m.scans) {
    s.scans.push_back({r.stamp, r.T_local_sensor, r.odometry, r.node_scan, r.anchor, r.T_anchor_scan});
  }
  for (const Impl::NodeScan& n : m.node_scans) s.node_scans.push_back({n.graph_node, n.scan, *n.points, n.T_local_sensor});
  for (const Impl::SubmapRecord& r : m.submap_records) s.submap_records.push_back({r.graph_node, r.node_scans, r.finished});
  for (std::size_t i = 0; i < m.graph.node_count(); ++i) {
    s.graph_nodes.push_back({m.graph.kind(i), m.graph.raw_pose(i), m.graph.is_fixed(i)});
  }
  s.constraints = m.graph.constraints();
  {
    const std::lock_guard<std::mutex> lock(m.found_mutex);
    for (const Impl::Found& f : m.found) s.pending_matches.push_back({f.submap, f.node_scan, f.T_submap_sensor});
    s.search_jobs = m.search_jobs;
    s.connected_search_jobs = m.connected_search_jobs;
  }
  s.T_global_local = m.T_global_local;
  s.newest_closure_node = m.newest_closure_node;
  s.pending_closures = m.pending_closures;
  s.nodes_at_last_optimization = m.nodes_at_last_optimization;
  s.finished_submaps = m.finished_count;
  s.loop_closures = m.loop_closures;
  s.optimizations = m.optimizations;
  return s;
}

Result<std::unique_ptr<Slam2d>> Slam2d::from_state(const Slam2dOptions& options, const Slam2dState& s) {
  if (const std::optional<std::string> why = check_state(options, s)) return Error{"Slam2d state: " + *why};
  auto slam = std::make_unique<Slam2d>(options);
  Impl& m = *slam->impl_;
  std::vector<std::unique_ptr<Submap2d>> submaps;
  for (const SubmapState2d& in : s.submaps) {
    auto submap = std::make_unique<Submap2d>(in.T_local_submap, options.local.submaps);
    import_tsdf_blocks(in.fine_blocks, submap->fine_for_restore());
    import_tsdf_blocks(in.coarse_blocks, submap->coarse_for_restore());
    submap->restore_counters(in.insertions, in.fine_bounds, in.coarse_bounds);
    submaps.push_back(std::move(submap));
  }
  m.local.restore(s.local, std::move(submaps));
  for (const Slam2dState::Scan& r : s.scans) {
    m.scans.push_back({r.stamp, r.T_local_sensor, r.odometry, r.node_scan, r.anchor, r.T_anchor_scan});
  }
  for (const Slam2dState::NodeScan& n : s.node_scans) {
    m.node_scans.push_back({n.graph_node, n.scan, std::make_shared<const std::vector<Eigen::Vector2d>>(n.points),
                            n.T_local_sensor});
  }
  for (const Slam2dState::SubmapRecord& r : s.submap_records) m.submap_records.push_back({r.graph_node, r.node_scans, r.finished});
  for (std::size_t i = 0; i < s.graph_nodes.size(); ++i) {
    const Slam2dState::GraphNode& n = s.graph_nodes[i];
    m.graph.add_node(n.kind, Rigid2d());
    m.graph.set_raw_pose(i, n.x_y_theta);
    m.graph.set_fixed(i, n.fixed);
  }
  for (const PoseGraphConstraint2d& c : s.constraints) {
    try {
      m.graph.add_constraint(c);
    } catch (const std::exception& e) {  // from == to or an information matrix that is not SPD
      return Error{std::string("Slam2d state: constraint rejected: ") + e.what()};
    }
  }
  for (const Slam2dState::Match& f : s.pending_matches) m.found.push_back({f.submap, f.node_scan, f.T_submap_sensor});
  m.search_jobs = s.search_jobs;
  m.connected_search_jobs = s.connected_search_jobs;
  m.T_global_local = s.T_global_local;
  m.newest_closure_node = s.newest_closure_node;
  m.pending_closures = s.pending_closures;
  m.nodes_at_last_optimization = s.nodes_at_last_optimization;
  m.finished_count = s.finished_submaps;
  m.loop_closures = s.loop_closures;
  m.optimizations = s.optimizations;
  return slam;
}

Result<void> Slam2d::save(const std::filesystem::path& path) { return save_slam2d_state(export_state(), path); }

Result<std::unique_ptr<Slam2d>> Slam2d::load(const std::filesystem::path& path, const Slam2dOptions& options) {
  Result<Slam2dState> state = load_slam2d_state(path);
  if (!state) return state.error();
  Result<std::unique_ptr<Slam2d>> slam = from_state(options, *state);
  if (!slam) return Error{path.string() + ": " + slam.error().message};
  return slam;
}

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
  s.wide_rotation_searches = impl_->local.wide_searches();
  s.wide_rotation_adopted = impl_->local.wide_searches_adopted();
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
  if (impl_->localizing()) {
    s.scans = impl_->loc_trajectory.size();
    s.matched_scans = impl_->loc_localized;
    s.relocalizations = impl_->loc_relocalizations;
  }
  return s;
}

}  // namespace cairn::mapping
