#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <numbers>
#include <vector>

#include "cairn/mapping/evaluation/odometry_degradation.h"
#include "cairn/mapping/slam2d/loop_search_window_2d.h"
#include "cairn/mapping/slam2d/slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"
#include "cairn/mapping/slam2d/slam_2d_state_file.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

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

// Odometry that gets three in-place turns wrong by 20 deg (a slipping track): beyond the narrow
// rotation search and the correction limit, so the narrow matcher keeps the wrong heading; the
// escalation's wide search finds the turn because the wrong heading fits the submap poorly.
TEST(Slam2d, WideRotationSearchRecoversTurnsTheOdometryGotWrong) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  std::vector<Rigid2d> odometry{truth.front()};
  std::size_t turns_seen = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    Rigid2d step = truth[i - 1].inverse() * truth[i];
    if (step.translation().norm() < 1e-9 && ++turns_seen % 7 == 3) step = step * Rigid2d({0.0, 0.0}, 20.0 * std::numbers::pi / 180.0);
    odometry.push_back(odometry.back() * step);
  }
  ASSERT_GE(turns_seen / 7, 3U);

  const auto run = [&](double wide_window_deg) {
    Slam2dOptions o = test_options(false);
    o.local.wide_rotation_search_window_deg = wide_window_deg;
    Slam2d slam(o);
    for (std::size_t i = 0; i < truth.size(); ++i) slam.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), odometry[i]);
    slam.finish();
    return std::make_pair(slam.trajectory(), slam.statistics());
  };
  const auto [narrow, narrow_stats] = run(0.0);
  EXPECT_EQ(narrow_stats.wide_rotation_searches, 0U);
  EXPECT_GT(max_position_error(narrow, truth), 1.0);  // a wrong heading carried on
  std::printf("narrow: worst %.3f m; wide: ", max_position_error(narrow, truth));

  const auto [wide, wide_stats] = run(45.0);
  ASSERT_EQ(wide.size(), truth.size());
  std::printf("worst %.3f m, %zu wide searches, %zu adopted\n", max_position_error(wide, truth),
              wide_stats.wide_rotation_searches, wide_stats.wide_rotation_adopted);
  EXPECT_LT(max_position_error(wide, truth), 0.1);
  EXPECT_GE(wide_stats.wide_rotation_adopted, 3U);
  EXPECT_LE(wide_stats.wide_rotation_searches, truth.size() / 4);  // only the poor fits escalate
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

TEST(Slam2d, SearchWindowsGrowWithThePathBetweenThePair) {
  Slam2dOptions options = test_options(true);
  // Every local correction rejected: the scans keep their (degraded) odometry poses, so the seeds of
  // the revisits are off by the odometry's drift.
  options.local.max_correction_m = 1e-9;
  const LoopRun full = run_loop(options);
  ASSERT_GT(full.stats.loop_closures, 0U);
  // Windows of next to nothing whatever the path: the seeds' errors are not covered, fewer closures.
  options.loop_closure.min_linear_search_window_m = 0.0;
  options.loop_closure.min_angular_search_window_deg = 0.0;
  options.loop_closure.window_growth_per_m = 1e-6;
  options.loop_closure.angular_window_growth_deg_per_m = 1e-6;
  const LoopRun tiny = run_loop(options);
  EXPECT_LT(tiny.stats.loop_closures, full.stats.loop_closures);
  // Growth that covers this odometry's drift over the loop (~14 m): the same closures as the full window.
  options.loop_closure.min_linear_search_window_m = 0.5;
  options.loop_closure.min_angular_search_window_deg = 5.0;
  options.loop_closure.window_growth_per_m = 0.1;
  options.loop_closure.angular_window_growth_deg_per_m = 1.0;
  const LoopRun grown = run_loop(options);
  EXPECT_EQ(grown.stats.loop_closures, full.stats.loop_closures);
}

TEST(SubmapPathLengths, FollowsTheChainAndShortcutsThroughClosures) {
  // Five submaps along a line 1 m apart, then back towards the start: 0 1 2 3 4 at x = 0 1 2 3 4.
  const std::vector<Eigen::Vector2d> origins = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}};
  const std::vector<double> chain = submap_path_lengths(origins, {}, 0);
  ASSERT_EQ(chain.size(), 5U);
  EXPECT_DOUBLE_EQ(chain[0], 0.0);
  EXPECT_DOUBLE_EQ(chain[4], 4.0);
  EXPECT_DOUBLE_EQ(submap_path_lengths(origins, {}, 2)[0], 2.0);
  // A closure between 4 and 1: from 0, submap 4 is 1 m away (0 -> 1 -> 4), 3 is 2 m (via 4).
  const std::vector<double> closed = submap_path_lengths(origins, {{4, 1}}, 0);
  EXPECT_DOUBLE_EQ(closed[4], 1.0);
  EXPECT_DOUBLE_EQ(closed[3], 2.0);
  EXPECT_DOUBLE_EQ(closed[2], 2.0);
  EXPECT_THROW(submap_path_lengths(origins, {}, 5), std::out_of_range);
  EXPECT_THROW(submap_path_lengths(origins, {{0, 9}}, 0), std::out_of_range);
}

TEST(LoopSearchWindow2d, GrowsFromTheMinimumAndIsCappedAtTheFullWindow) {
  LoopClosure2dOptions o;
  o.linear_search_window_m = 4.0;
  o.angular_search_window_deg = 30.0;
  LoopSearchWindow2d w = loop_search_window(o, 100.0);  // growth off: the full window
  EXPECT_EQ(w.linear_m, 4.0);
  EXPECT_EQ(w.angular_deg, 30.0);
  o.min_linear_search_window_m = 1.0;
  o.min_angular_search_window_deg = 10.0;
  o.window_growth_per_m = 0.1;
  o.angular_window_growth_deg_per_m = 1.0;
  w = loop_search_window(o, 0.0);
  EXPECT_DOUBLE_EQ(w.linear_m, 1.0);
  EXPECT_DOUBLE_EQ(w.angular_deg, 10.0);
  w = loop_search_window(o, 10.0);
  EXPECT_DOUBLE_EQ(w.linear_m, 2.0);
  EXPECT_DOUBLE_EQ(w.angular_deg, 20.0);
  w = loop_search_window(o, 1000.0);
  EXPECT_DOUBLE_EQ(w.linear_m, 4.0);
  EXPECT_DOUBLE_EQ(w.angular_deg, 30.0);
}

TEST(Slam2dOptions, ReadsTheWindowGrowthKeys) {
  ConfigMap ok = ConfigMap::load_string(
      "loop_closure: {min_linear_search_window_m: 0.8, min_angular_search_window_deg: 8.0, window_growth_per_m: 0.05, "
      "angular_window_growth_deg_per_m: 0.5}\n",
      "t.yaml");
  const Slam2dOptions o = read_slam2d_options(ok);
  EXPECT_EQ(o.loop_closure.min_linear_search_window_m, 0.8);
  EXPECT_EQ(o.loop_closure.min_angular_search_window_deg, 8.0);
  EXPECT_EQ(o.loop_closure.window_growth_per_m, 0.05);
  EXPECT_EQ(o.loop_closure.angular_window_growth_deg_per_m, 0.5);
  EXPECT_EQ(Slam2dOptions{}.loop_closure.window_growth_per_m, 0.0);  // off unless configured
  ConfigMap negative = ConfigMap::load_string("loop_closure: {window_growth_per_m: -0.1}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(negative), ConfigError);
}

TEST(Slam2dOptions, ReadsTheWideRotationSearchKeys) {
  ConfigMap ok = ConfigMap::load_string(
      "local_matching: {wide_rotation_search_window_deg: 45.0, wide_search_min_fit_fraction: 0.25, "
      "wide_search_max_fit_ratio: 0.9}\n",
      "t.yaml");
  const Slam2dOptions o = read_slam2d_options(ok);
  EXPECT_EQ(o.local.wide_rotation_search_window_deg, 45.0);
  EXPECT_EQ(o.local.wide_search_min_fit_fraction, 0.25);
  EXPECT_EQ(o.local.wide_search_max_fit_ratio, 0.9);
  EXPECT_EQ(Slam2dOptions{}.local.wide_rotation_search_window_deg, 0.0);  // off unless configured
  ConfigMap too_wide = ConfigMap::load_string("local_matching: {wide_rotation_search_window_deg: 200.0}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(too_wide), ConfigError);
  ConfigMap ratio = ConfigMap::load_string("local_matching: {wide_search_max_fit_ratio: 1.5}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(ratio), ConfigError);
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

TEST(Slam2dOptions, ReadsTheLocalizationKeys) {
  ConfigMap ok = ConfigMap::load_string(
      "localization: {max_mean_abs_tsdf_m: 0.07, relocalization_max_mean_abs_tsdf_m: 0.2, candidate_submaps: 5}\n",
      "t.yaml");
  const Slam2dOptions o = read_slam2d_options(ok);
  EXPECT_EQ(o.localization.max_mean_abs_tsdf_m, 0.07);
  EXPECT_EQ(o.localization.relocalization_max_mean_abs_tsdf_m, 0.2);
  EXPECT_EQ(o.localization.candidate_submaps, 5U);
  EXPECT_EQ(o.mode, Slam2dMode::kMapping);  // the caller chooses the mode
  ConfigMap zero = ConfigMap::load_string("localization: {candidate_submaps: 0}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(zero), ConfigError);
  ConfigMap mode = ConfigMap::load_string("localization: {mode: localization}\n", "t.yaml");
  EXPECT_THROW(read_slam2d_options(mode), ConfigError);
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


// --- Saving, loading and localisation -------------------------------------------------------------

std::filesystem::path temp_file(const std::string& suffix) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::filesystem::path(::testing::TempDir()) /
         (std::string("cairn_") + info->test_suite_name() + "_" + info->name() + "_" + suffix);
}

std::vector<Rigid2d> degraded_loop_odometry(const std::vector<Rigid2d>& truth) {
  OdometryDegradationOptions bad;
  bad.scale_error = 0.03;
  bad.heading_bias_deg_per_m = 1.0;
  return degrade_odometry(truth, bad);
}

bool same_blocks(const std::vector<TsdfBlockState2d>& a, const std::vector<TsdfBlockState2d>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].index != b[i].index) return false;
    if (std::memcmp(a[i].cells.data(), b[i].cells.data(), sizeof(TsdfCell2d) * a[i].cells.size()) != 0) return false;
  }
  return true;
}

bool same_pose(const Rigid2d& a, const Rigid2d& b) {
  return a.translation() == b.translation() && a.angle_rad() == b.angle_rad();
}

// Node poses, submap cells (both grids) and constraints equal bit for bit.
void expect_same_state(const Slam2dState& a, const Slam2dState& b) {
  ASSERT_EQ(a.graph_nodes.size(), b.graph_nodes.size());
  for (std::size_t i = 0; i < a.graph_nodes.size(); ++i) {
    EXPECT_EQ(a.graph_nodes[i].x_y_theta, b.graph_nodes[i].x_y_theta) << i;
    EXPECT_EQ(a.graph_nodes[i].kind, b.graph_nodes[i].kind) << i;
    EXPECT_EQ(a.graph_nodes[i].fixed, b.graph_nodes[i].fixed) << i;
  }
  ASSERT_EQ(a.submaps.size(), b.submaps.size());
  for (std::size_t i = 0; i < a.submaps.size(); ++i) {
    EXPECT_TRUE(same_pose(a.submaps[i].T_local_submap, b.submaps[i].T_local_submap)) << i;
    EXPECT_EQ(a.submaps[i].insertions, b.submaps[i].insertions) << i;
    EXPECT_TRUE(same_blocks(a.submaps[i].fine_blocks, b.submaps[i].fine_blocks)) << i;
    EXPECT_TRUE(same_blocks(a.submaps[i].coarse_blocks, b.submaps[i].coarse_blocks)) << i;
    EXPECT_EQ(a.submaps[i].fine_bounds.min(), b.submaps[i].fine_bounds.min()) << i;
    EXPECT_EQ(a.submaps[i].coarse_bounds.max(), b.submaps[i].coarse_bounds.max()) << i;
  }
  ASSERT_EQ(a.constraints.size(), b.constraints.size());
  for (std::size_t i = 0; i < a.constraints.size(); ++i) {
    EXPECT_EQ(a.constraints[i].from_node, b.constraints[i].from_node) << i;
    EXPECT_EQ(a.constraints[i].to_node, b.constraints[i].to_node) << i;
    EXPECT_EQ(a.constraints[i].kind, b.constraints[i].kind) << i;
    EXPECT_TRUE(same_pose(a.constraints[i].T_from_to, b.constraints[i].T_from_to)) << i;
    EXPECT_EQ(a.constraints[i].information, b.constraints[i].information) << i;
  }
  ASSERT_EQ(a.scans.size(), b.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) EXPECT_EQ(a.scans[i].stamp, b.scans[i].stamp) << i;
  ASSERT_EQ(a.node_scans.size(), b.node_scans.size());
  for (std::size_t i = 0; i < a.node_scans.size(); ++i) EXPECT_EQ(a.node_scans[i].points, b.node_scans[i].points) << i;
  EXPECT_TRUE(same_pose(a.T_global_local, b.T_global_local));
  EXPECT_EQ(a.loop_closures, b.loop_closures);
}

TEST(Slam2dStateFile, RoundTripIsBitExactAndMappingContinuesIdentically) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  const std::vector<Rigid2d> odometry = degraded_loop_odometry(truth);
  const Slam2dOptions options = test_options(true);
  const std::size_t split = truth.size() * 3 / 4;  // after the first loop closures, before the last ones
  const auto scan_at = [&](std::size_t i) { return simulate(world, truth[i], 0.1 * static_cast<double>(i)); };

  Slam2d reference(options);  // never saved
  Slam2d original(options);
  for (std::size_t i = 0; i < split; ++i) {
    reference.add_scan(scan_at(i), odometry[i]);
    original.add_scan(scan_at(i), odometry[i]);
  }
  const std::filesystem::path path = temp_file("state.cslam2d");
  ASSERT_TRUE(original.save(path).ok());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const Slam2dState saved = original.export_state();
  ASSERT_GT(saved.loop_closures, 0U);
  ASSERT_GE(saved.submaps.size(), 3U);

  Result<std::unique_ptr<Slam2d>> loaded = Slam2d::load(path, options);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  Slam2d& restored = **loaded;
  expect_same_state(saved, restored.export_state());
  EXPECT_EQ(restored.trajectory_stamps(), original.trajectory_stamps());
  EXPECT_EQ(restored.statistics().submaps, original.statistics().submaps);

  // Deterministic mode: continuing the restored run equals continuing the original and a run that
  // was never saved, bit for bit.
  for (std::size_t i = split; i < truth.size(); ++i) {
    reference.add_scan(scan_at(i), odometry[i]);
    original.add_scan(scan_at(i), odometry[i]);
    restored.add_scan(scan_at(i), odometry[i]);
  }
  reference.finish();
  original.finish();
  restored.finish();
  const std::vector<Rigid2d> expected = reference.trajectory();
  const std::vector<Rigid2d> from_original = original.trajectory();
  const std::vector<Rigid2d> from_restored = restored.trajectory();
  ASSERT_EQ(from_restored.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_TRUE(same_pose(from_original[i], expected[i])) << i;
    EXPECT_TRUE(same_pose(from_restored[i], expected[i])) << i;
  }
  EXPECT_GT(restored.statistics().loop_closures, saved.loop_closures);
  EXPECT_LT(max_position_error(from_restored, truth), 0.1);
  expect_same_state(original.export_state(), restored.export_state());
  std::filesystem::remove(path);
}

std::vector<char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The error of loading `bytes` (empty if it loaded).
std::string load_error(const std::filesystem::path& path, const std::vector<char>& bytes, const Slam2dOptions& options) {
  write_bytes(path, bytes);
  Result<std::unique_ptr<Slam2d>> loaded = Slam2d::load(path, options);
  return loaded.ok() ? std::string() : loaded.error().message;
}

TEST(Slam2dStateFile, RejectsTruncatedCorruptedWrongVersionAndMismatchedFiles) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  const Slam2dOptions options = test_options(false);
  Slam2d slam(options);
  for (std::size_t i = 0; i < 30; ++i) slam.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), truth[i]);
  const std::filesystem::path good = temp_file("good.cslam2d");
  ASSERT_TRUE(slam.save(good).ok());
  const std::vector<char> bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 1000U);
  EXPECT_EQ(std::string(bytes.data(), 8), "CAIRNS2D");
  const std::filesystem::path bad = temp_file("bad.cslam2d");
  const std::string name = bad.string();

  for (const std::size_t keep : {std::size_t{0}, std::size_t{5}, std::size_t{13}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string e = load_error(bad, std::vector<char>(bytes.begin(), bytes.begin() + static_cast<long>(keep)), options);
    EXPECT_NE(e.find(name), std::string::npos) << keep << ": " << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("bad magic") != std::string::npos) << keep << ": " << e;
    EXPECT_NE(e.find("offset"), std::string::npos) << keep << ": " << e;
  }
  std::vector<char> corrupted = bytes;
  corrupted[bytes.size() / 2] = static_cast<char>(corrupted[bytes.size() / 2] ^ 0x10);
  std::string e = load_error(bad, corrupted, options);
  EXPECT_NE(e.find("CRC"), std::string::npos) << e;
  EXPECT_NE(e.find(name), std::string::npos) << e;

  std::vector<char> version = bytes;
  version[8] = 2;  // format version (u32 little-endian at offset 8)
  e = load_error(bad, version, options);
  EXPECT_NE(e.find("format version 2"), std::string::npos) << e;

  std::vector<char> magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(load_error(bad, magic, options).find("bad magic"), std::string::npos);

  Slam2dOptions other_geometry = options;
  other_geometry.local.submaps.fine_resolution_m = 0.04;
  e = load_error(bad, bytes, other_geometry);
  EXPECT_NE(e.find("map geometry"), std::string::npos) << e;
  EXPECT_TRUE(load_error(bad, bytes, options).empty());

  // A well-formed file (valid CRC) whose indices do not fit together.
  Slam2dState inconsistent = slam.export_state();
  ASSERT_FALSE(inconsistent.constraints.empty());
  inconsistent.constraints.front().to_node = inconsistent.graph_nodes.size() + 7;
  ASSERT_TRUE(save_slam2d_state(inconsistent, bad).ok());
  Result<std::unique_ptr<Slam2d>> loaded = Slam2d::load(bad, options);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("constraint: node index out of range"), std::string::npos)
      << loaded.error().message;

  EXPECT_NE(load_error(temp_file("missing_dir") / "x", {}, options).find("cannot open"), std::string::npos);
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
}

// Worst position (m) and heading (rad) error from index `first` on.
std::pair<double, double> max_errors_after(const std::vector<Rigid2d>& estimate, const std::vector<Rigid2d>& truth_in_map,
                                           std::size_t first) {
  std::pair<double, double> worst{0.0, 0.0};
  for (std::size_t i = first; i < truth_in_map.size(); ++i) {
    worst.first = std::max(worst.first, (estimate[i].translation() - truth_in_map[i].translation()).norm());
    worst.second = std::max(worst.second, std::fabs(std::remainder(estimate[i].angle_rad() - truth_in_map[i].angle_rad(),
                                                                   2.0 * std::numbers::pi)));
  }
  return worst;
}

TEST(Slam2dLocalization, ConvergesFromAWrongInitialPoseAndLeavesTheMapUnchanged) {
  const std::vector<Segment> world = room();
  const std::vector<Rigid2d> truth = loop_path();
  const std::vector<Rigid2d> odometry = degraded_loop_odometry(truth);
  Slam2dOptions options = test_options(true);
  Slam2d mapper(options);
  for (std::size_t i = 0; i < truth.size(); ++i) mapper.add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), odometry[i]);
  mapper.finish();
  const std::filesystem::path path = temp_file("map.cslam2d");
  ASSERT_TRUE(mapper.save(path).ok());
  const Slam2dState saved = mapper.export_state();
  // The map frame is the first mapped scan's pose; the truth expressed in it:
  const Rigid2d T_map_world = mapper.trajectory().front() * truth.front().inverse();

  options.mode = Slam2dMode::kLocalization;
  Result<std::unique_ptr<Slam2d>> loaded = Slam2d::load(path, options);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  Slam2d& localizer = **loaded;
  // Second run of the same world: starts 0.5 m and 5 deg off, odometry from another degradation.
  OdometryDegradationOptions other;
  other.scale_error = -0.04;
  other.heading_bias_deg_per_m = -1.5;
  const std::vector<Rigid2d> second_odometry = degrade_odometry(truth, other);
  const Rigid2d offset({0.5, 0.0}, 5.0 * std::numbers::pi / 180.0);
  localizer.set_initial_pose(T_map_world * truth.front() * offset);
  std::vector<Rigid2d> truth_in_map;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(localizer.add_scan(simulate(world, truth[i], 100.0 + 0.1 * static_cast<double>(i)), second_odometry[i]), i);
    truth_in_map.push_back(T_map_world * truth[i]);
  }
  localizer.finish();
  const std::vector<Rigid2d> estimate = localizer.trajectory();
  ASSERT_EQ(estimate.size(), truth.size());
  EXPECT_GT((estimate.front().translation() - (T_map_world * truth.front() * offset).translation()).norm(), 0.3)
      << "the first scan should have moved off the wrong guess";
  const auto [position_error_m, heading_error_rad] = max_errors_after(estimate, truth_in_map, 3);
  EXPECT_LT(position_error_m, 0.05);  // measured 0.021
  EXPECT_LT(heading_error_rad, 1.0 * std::numbers::pi / 180.0);
  const Slam2dStatistics stats = localizer.statistics();
  EXPECT_EQ(stats.scans, truth.size());
  EXPECT_GE(stats.matched_scans, truth.size() * 95 / 100);
  EXPECT_GE(stats.relocalizations, 1U);
  EXPECT_EQ(localizer.trajectory_stamps().front(), Time::from_seconds(100.0));
  // The map is frozen.
  EXPECT_EQ(stats.submaps, saved.submap_records.size());
  expect_same_state(saved, localizer.export_state());

  // Without a guess: global relocalisation over the whole extent of every loaded submap.
  Result<std::unique_ptr<Slam2d>> global = Slam2d::load(path, options);
  ASSERT_TRUE(global.ok());
  for (std::size_t i = 0; i < 10; ++i) (*global)->add_scan(simulate(world, truth[i], 0.1 * static_cast<double>(i)), second_odometry[i]);
  const auto [global_position_error_m, global_heading_error_rad] = max_errors_after(
      (*global)->trajectory(), std::vector<Rigid2d>(truth_in_map.begin(), truth_in_map.begin() + 10), 0);
  EXPECT_LT(global_position_error_m, 0.05);
  EXPECT_LT(global_heading_error_rad, 1.0 * std::numbers::pi / 180.0);
  EXPECT_GE((*global)->statistics().relocalizations, 1U);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace cairn::mapping
