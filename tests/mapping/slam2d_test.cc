#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "cairn/mapping/evaluation/odometry_degradation.h"
#include "cairn/mapping/slam2d/slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"

namespace cairn::mapping {
namespace {

struct Segment {
  Eigen::Vector2d a, b;
};

// A 12 x 8 m room with two boxes: enough structure to fix all three degrees of freedom.
std::vector<Segment> room() {
  std::vector<Segment> s;
  const auto box = [&](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(-6.0, -4.0, 6.0, 4.0);
  box(-2.0, 1.0, -1.0, 1.6);
  box(2.5, -2.5, 3.3, -1.2);
  return s;
}

LaserScan2d simulate(const std::vector<Segment>& world, const Rigid2d& pose, double t_s) {
  LaserScan2d scan;
  scan.stamp = Time::from_seconds(t_s);
  scan.angle_min_rad = -std::numbers::pi / 2;
  scan.angle_increment_rad = std::numbers::pi / 180.0;
  scan.range_min_m = 0.05F;
  scan.range_max_m = 30.0F;
  for (int i = 0; i <= 180; ++i) {
    const double a = pose.angle_rad() + scan.angle_rad(static_cast<std::size_t>(i));
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const Eigen::Vector2d o = pose.translation();
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : world) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::fabs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    scan.ranges_m.push_back(static_cast<float>(best));
  }
  return scan;
}

// A loop around the room: 4 m x 3 m rectangle, 0.25 m steps.
std::vector<Rigid2d> loop_path() {
  std::vector<Rigid2d> path;
  Rigid2d p({-3.5, -2.5}, 0.0);
  for (int side = 0; side < 4; ++side) {
    const int steps = side % 2 == 0 ? 28 : 20;
    for (int i = 0; i < steps; ++i) {
      path.push_back(p);
      p = p * Rigid2d({0.25, 0.0}, 0.0);
    }
    for (int i = 0; i < 6; ++i) {  // turn 90 deg in place
      path.push_back(p);
      p = p * Rigid2d({0.0, 0.0}, std::numbers::pi / 12);
    }
  }
  return path;
}

Slam2dOptions test_options(bool loop_closure) {
  Slam2dOptions o;
  o.local.submaps.insertions_per_submap = 20;
  o.local.motion_filter.max_distance_m = 0.2;
  o.loop_closure.enabled = loop_closure;
  o.loop_closure.threads = 2;
  o.loop_closure.deterministic = true;
  return o;
}

double max_position_error(const std::vector<Rigid2d>& estimate, const std::vector<Rigid2d>& truth) {
  // Both start at the first pose: compare in the frame of the first pose.
  double worst = 0.0;
  const Rigid2d T = truth.front() * estimate.front().inverse();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    worst = std::max(worst, ((T * estimate[i]).translation() - truth[i].translation()).norm());
  }
  return worst;
}

TEST(Slam2d, ScanMatchingCorrectsBiasedOdometryInARoom) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  OdometryDegradationOptions bad;
  bad.scale_error = 0.05;
  bad.heading_bias_deg_per_m = 2.0;
  const std::vector<Rigid2d> odometry = degrade_odometry(truth, bad);
  EXPECT_GT(max_position_error(odometry, truth), 1.0);  // the odometry alone is far off

  Slam2d slam(test_options(false));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(slam.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), odometry[i]), i);
  }
  slam.finish();
  const std::vector<Rigid2d> estimate = slam.trajectory();
  ASSERT_EQ(estimate.size(), truth.size());
  EXPECT_LT(max_position_error(estimate, truth), 0.1);
  const Slam2dStatistics s = slam.statistics();
  EXPECT_GT(s.matched_scans, truth.size() * 9 / 10);
  EXPECT_GE(s.finished_submaps, 2U);
  EXPECT_EQ(s.loop_closures, 0U);
}

TEST(Slam2d, LoopClosureRunsAndLockstepRunsAreReproducible) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  OdometryDegradationOptions bad;
  bad.scale_error = 0.03;
  bad.heading_bias_deg_per_m = 1.0;
  const std::vector<Rigid2d> odometry = degrade_odometry(truth, bad);
  std::vector<Rigid2d> first;
  for (int run = 0; run < 2; ++run) {
    Slam2d slam(test_options(true));
    for (std::size_t i = 0; i < truth.size(); ++i) slam.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), odometry[i]);
    slam.finish();
    const std::vector<Rigid2d> estimate = slam.trajectory();
    EXPECT_LT(max_position_error(estimate, truth), 0.1);
    EXPECT_GT(slam.statistics().loop_closures, 0U);
    if (run == 0) {
      first = estimate;
    } else {
      for (std::size_t i = 0; i < estimate.size(); ++i) {
        EXPECT_EQ(estimate[i].translation(), first[i].translation()) << i;
      }
    }
  }
}

struct LoopRun {
  std::vector<Rigid2d> estimate;
  Slam2dStatistics stats;
  double max_error_m = 0.0;
};

// The room loop with degraded odometry, mapped with `options`.
LoopRun run_loop(const Slam2dOptions& options) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  OdometryDegradationOptions bad;
  bad.scale_error = 0.03;
  bad.heading_bias_deg_per_m = 1.0;
  const std::vector<Rigid2d> odometry = degrade_odometry(truth, bad);
  Slam2d slam(options);
  for (std::size_t i = 0; i < truth.size(); ++i) slam.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), odometry[i]);
  slam.finish();
  LoopRun run;
  run.estimate = slam.trajectory();
  run.stats = slam.statistics();
  run.max_error_m = max_position_error(run.estimate, truth);
  return run;
}

TEST(Slam2d, CandidateCapBoundsTheSearchesPerFinishedSubmap) {
  Slam2dOptions options = test_options(true);
  options.loop_closure.scan_stride = 3;
  const LoopRun unbounded = run_loop(options);
  options.loop_closure.max_candidate_submaps = 2;
  const LoopRun bounded = run_loop(options);
  // Each finished submap holds at most insertions_per_submap scan nodes, of which every third is searched
  // against at most two targets.
  const std::size_t chosen_per_submap = (options.local.submaps.insertions_per_submap + 2) / 3;
  EXPECT_LE(bounded.stats.search_jobs, bounded.stats.finished_submaps * chosen_per_submap * 2);
  EXPECT_GT(unbounded.stats.search_jobs, bounded.stats.finished_submaps * chosen_per_submap * 2);  // the cap binds
  EXPECT_GT(bounded.stats.search_jobs, 0U);
  EXPECT_LT(bounded.max_error_m, 0.1);
  EXPECT_LT(unbounded.max_error_m, 0.1);
}

TEST(Slam2d, OptimisesOnlyEveryNNodes) {
  Slam2dOptions options = test_options(true);
  const LoopRun every_submap = run_loop(options);
  options.loop_closure.optimize_every_n_nodes = 60;
  const LoopRun every_60 = run_loop(options);
  ASSERT_GT(every_60.stats.loop_closures, 0U);
  // At most one solve per 60 new nodes, plus the final one of finish().
  EXPECT_LE(every_60.stats.optimizations, every_60.stats.scan_nodes / 60 + 1);
  EXPECT_GE(every_60.stats.optimizations, 1U);
  EXPECT_GT(every_submap.stats.optimizations, every_60.stats.optimizations);
  EXPECT_LT(every_60.max_error_m, 0.1);
  EXPECT_GT(every_60.stats.optimization_time_s, 0.0);
}

TEST(Slam2d, MatcherCacheDoesNotChangeTheResult) {
  Slam2dOptions options = test_options(true);
  options.loop_closure.max_cached_matchers = 1000;
  const LoopRun cached = run_loop(options);
  options.loop_closure.max_cached_matchers = 1;
  const LoopRun rebuilt = run_loop(options);
  // Lockstep: the jobs of one finished submap have distinct targets, so each target is built once.
  EXPECT_LE(cached.stats.matchers_built, cached.stats.finished_submaps);
  EXPECT_GT(rebuilt.stats.matchers_built, cached.stats.matchers_built);
  ASSERT_EQ(cached.estimate.size(), rebuilt.estimate.size());
  for (std::size_t i = 0; i < cached.estimate.size(); ++i) {
    EXPECT_EQ(cached.estimate[i].translation(), rebuilt.estimate[i].translation()) << i;
  }
  EXPECT_GT(cached.stats.search_time_s, 0.0);
}

TEST(Slam2d, ConnectedPairsAreSearchedWithTheNarrowWindow) {
  Slam2dOptions options = test_options(true);
  const LoopRun full = run_loop(options);
  EXPECT_EQ(full.stats.connected_search_jobs, 0U);  // off by default
  options.loop_closure.connected_linear_search_window_m = 0.5;
  options.loop_closure.connected_angular_search_window_deg = 5.0;
  const LoopRun narrow = run_loop(options);
  EXPECT_GT(narrow.stats.connected_search_jobs, 0U);
  EXPECT_LE(narrow.stats.connected_search_jobs, narrow.stats.search_jobs);
  EXPECT_GT(narrow.stats.loop_closures, 0U);
  EXPECT_LT(narrow.max_error_m, 0.1);
  options.loop_closure.connected_lookback_nodes = 0;  // only closures from the submap's own first node on
  const LoopRun short_lookback = run_loop(options);
  EXPECT_LT(short_lookback.stats.connected_search_jobs, narrow.stats.connected_search_jobs);
  EXPECT_GT(narrow.stats.local_matching_time_s, 0.0);
  EXPECT_GT(narrow.stats.local_insertion_time_s, 0.0);
}

TEST(Slam2dOptions, ReadsTheSearchBudgetKeys) {
  ConfigMap ok = ConfigMap::load_string(
      "loop_closure: {max_candidate_submaps: 6, max_matches_per_submap_pair: 2, optimize_every_n_nodes: 50, "
      "max_cached_matchers: 8}\n",
      "t.yaml");
  const Slam2dOptions o = read_slam2d_options(ok);
  EXPECT_EQ(o.loop_closure.max_candidate_submaps, 6U);
  EXPECT_EQ(o.loop_closure.max_matches_per_submap_pair, 2U);
  EXPECT_EQ(o.loop_closure.optimize_every_n_nodes, 50U);
  EXPECT_EQ(o.loop_closure.max_cached_matchers, 8U);
  ConfigMap connected = ConfigMap::load_string(
      "loop_closure: {connected_linear_search_window_m: 1.0, connected_angular_search_window_deg: 10.0, "
      "connected_lookback_nodes: 40}\n",
      "t.yaml");
  const Slam2dOptions c = read_slam2d_options(connected);
  EXPECT_EQ(c.loop_closure.connected_linear_search_window_m, 1.0);
  EXPECT_EQ(c.loop_closure.connected_angular_search_window_deg, 10.0);
  EXPECT_EQ(c.loop_closure.connected_lookback_nodes, 40U);
  ConfigMap negative = ConfigMap::load_string("loop_closure: {connected_linear_search_window_m: -1}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(negative), ConfigError);
  ConfigMap zero_cache = ConfigMap::load_string("loop_closure: {max_cached_matchers: 0}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(zero_cache), ConfigError);
}

TEST(Slam2dOptions, ReadsTheYamlStrictly) {
  ConfigMap ok = ConfigMap::load_string("submaps: {insertions_per_submap: 12}\nloop_closure: {threads: 3}\n", "t.yaml");
  const Slam2dOptions o = read_slam2d_options(ok);
  EXPECT_EQ(o.local.submaps.insertions_per_submap, 12U);
  EXPECT_EQ(o.loop_closure.threads, 3U);
  ConfigMap typo = ConfigMap::load_string("submaps: {insertion_per_submap: 12}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(typo), ConfigError);
  ConfigMap range = ConfigMap::load_string("range: {min_m: 5.0, max_m: 2.0}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(range), ConfigError);
}

}  // namespace
}  // namespace cairn::mapping
