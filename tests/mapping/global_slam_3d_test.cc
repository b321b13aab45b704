#include "cairn/mapping/slam3d/global_slam_3d.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/slam3d/active_submaps_3d.h"
#include "hall_global_slam_options.h"
#include "synthetic_scene_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Submap3dOptions submap_options() { return testing::hall_submap_options(); }
GlobalSlam3dOptions test_options(bool lockstep) { return testing::hall_global_slam_options(lockstep); }

struct Drive {
  std::vector<Rigid3d> truth;
  std::vector<Rigid3d> odometry;  // T_local_base, drifting
};

// A bit more than one loop of the hall with 2.5 % scale error and 0.15 deg of yaw bias per 0.5 m step;
// submaps are built from the drifting poses, as the odometry would, and every sweep goes to each slam.
Drive drive(const std::vector<GlobalSlam3d*>& slams) {
  const testing::Hall3d hall;
  Drive d;
  d.truth = testing::elliptic_drive(0.5, 1.08);
  d.odometry = testing::drifting_odometry(d.truth, 1.025, 0.15 * kDeg);
  ActiveSubmaps3d active(submap_options());
  std::vector<Eigen::Vector3d> ends;
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const testing::Hall3d::Scan scan = hall.scan(d.truth[i], 2.0, 25.0);
    ends.clear();
    normals.clear();
    for (const Eigen::Vector3f& p : scan.points) ends.push_back(d.odometry[i] * Eigen::Vector3d(p.cast<double>()));
    for (const Eigen::Vector3d& n : scan.normals) normals.push_back(d.odometry[i].rotation() * n);
    const Eigen::Vector3d origin = d.odometry[i].translation();
    const InsertionResult3d inserted = active.insert(ends, {&origin, 1}, normals, d.odometry[i]);
    for (GlobalSlam3d* slam : slams) {
      slam->add_sweep(Time::from_seconds(0.1 * static_cast<double>(i)), d.odometry[i], scan.points, inserted.inserted_into);
    }
  }
  return d;
}

double position_error(const Rigid3d& a, const Rigid3d& b) { return (a.translation() - b.translation()).norm(); }

// Sweep where the drive is back at its start (first return after half the drive).
std::size_t loop_end(const Drive& d) {
  std::size_t best = d.truth.size() / 2;
  for (std::size_t i = d.truth.size() / 2; i < d.truth.size(); ++i) {
    if (position_error(d.truth[i], d.truth.front()) < position_error(d.truth[best], d.truth.front())) best = i;
  }
  return best;
}

double worst_position_error(const std::vector<Rigid3d>& poses, const std::vector<Rigid3d>& truth) {
  double worst_m = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) worst_m = std::max(worst_m, position_error(poses[i], truth[i]));
  return worst_m;
}

// Each drive (ray casting and submap building, the costly part) feeds two back-ends at once.
TEST(GlobalSlam3d, ClosesTheLoopOfADriftingDriveAndIsBitIdenticalInLockstep) {
  GlobalSlam3d first(test_options(true));
  GlobalSlam3dOptions small_cache = test_options(true);
  small_cache.max_cached_matchers = 2;  // pyramids are rebuilt, results must not change
  GlobalSlam3d second(small_cache);
  const Drive d = drive({&first, &second});
  const std::vector<Rigid3d> poses = first.finish();
  const std::vector<Rigid3d> again = second.finish();
  ASSERT_EQ(poses.size(), d.truth.size());
  const GlobalSlam3dStatistics stats = first.statistics();
  EXPECT_GT(stats.accepted, 0u);
  EXPECT_GT(stats.optimizations, 0u);
  EXPECT_EQ(stats.dropped_searches, 0u);
  EXPECT_EQ(stats.failed_searches, 0u);
  EXPECT_EQ(stats.sweeps, d.truth.size());
  EXPECT_EQ(stats.searches, stats.accepted + stats.rejected);
  EXPECT_GT(stats.matchers_built, 0u);
  EXPECT_LT(stats.matchers_built, stats.searches);  // one pyramid per submap, shared by its searches

  const std::size_t end = loop_end(d);
  EXPECT_GT(position_error(d.odometry[end], d.truth[end]), 1.0);  // the drift the back-end must remove
  EXPECT_LT(position_error(poses[end], d.truth[end]), 0.3);
  EXPECT_LT(position_error(poses.back(), d.truth.back()), 0.3);
  EXPECT_LT(worst_position_error(poses, d.truth), 0.5 * worst_position_error(d.odometry, d.truth));
  // The correction maps the newest odometry pose onto its optimised pose.
  EXPECT_LT(position_error(first.T_world_local() * d.odometry.back(), poses.back()), 1e-9);

  ASSERT_EQ(again.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ASSERT_EQ(poses[i].translation(), again[i].translation()) << "sweep " << i;
    ASSERT_EQ(poses[i].rotation().coeffs(), again[i].rotation().coeffs()) << "sweep " << i;
  }
  EXPECT_EQ(second.statistics().accepted, stats.accepted);
  EXPECT_GT(second.statistics().matchers_built, stats.matchers_built);
}

TEST(GlobalSlam3d, ClosesTheLoopInTheBackgroundAndCountsSearchesDroppedByAFullQueue) {
  GlobalSlam3d background(test_options(false));
  GlobalSlam3dOptions tiny_queue = test_options(false);
  tiny_queue.search_pool.num_threads = 1;
  tiny_queue.search_pool.max_queued_jobs = 1;
  GlobalSlam3d dropping(tiny_queue);
  const Drive d = drive({&background, &dropping});
  const std::vector<Rigid3d> poses = background.finish();
  dropping.finish();
  ASSERT_EQ(poses.size(), d.truth.size());
  const GlobalSlam3dStatistics full = background.statistics();
  EXPECT_GT(full.accepted, 0u);
  EXPECT_GT(full.optimizations, 0u);
  const std::size_t end = loop_end(d);
  EXPECT_LT(position_error(poses[end], d.truth[end]), 0.3);
  EXPECT_LT(position_error(poses.back(), d.truth.back()), 0.3);

  const GlobalSlam3dStatistics dropped = dropping.statistics();
  EXPECT_EQ(full.dropped_searches, 0u);
  EXPECT_GT(dropped.dropped_searches, 0u);
  EXPECT_LT(dropped.searches, full.searches);
  EXPECT_EQ(dropped.sweeps, full.sweeps);  // every sweep still became a node
}

TEST(GlobalSlam3d, ChainsSweepsWithoutSubmapsOrPointsAndNeverSearchesThem) {
  GlobalSlam3d slam(test_options(false));
  std::vector<Rigid3d> input;
  const std::vector<Eigen::Vector3f> one_point{Eigen::Vector3f(1.0F, 0.0F, 0.0F)};
  for (int i = 0; i < 25; ++i) {
    input.push_back(Rigid3d::from_translation_rpy({0.3 * i, 0.1 * i, 0.0}, 0.0, 0.0, 0.05 * i));
    const std::span<const Eigen::Vector3f> points = i % 2 == 0 ? std::span<const Eigen::Vector3f>() : one_point;
    EXPECT_EQ(slam.add_sweep(Time::from_seconds(i), input.back(), points, {}), static_cast<std::size_t>(i));
  }
  const std::vector<Rigid3d> poses = slam.finish();
  ASSERT_EQ(poses.size(), input.size());
  for (std::size_t i = 0; i < poses.size(); ++i) EXPECT_LT(position_error(poses[i], input[i]), 1e-9);
  const GlobalSlam3dStatistics stats = slam.statistics();
  EXPECT_EQ(stats.searches + stats.failed_searches + stats.dropped_searches, 0u);
  EXPECT_EQ(stats.submaps, 0u);
  EXPECT_EQ(slam.pose_graph().constraint_count(), input.size() - 1);
  EXPECT_EQ(slam.trajectory_stamps().back(), Time::from_seconds(24));
}

TEST(GlobalSlam3d, RejectsANonFinitePoseWithoutAddingIt) {
  GlobalSlam3d slam(test_options(true));
  const Rigid3d broken(Eigen::Vector3d(std::nan(""), 0.0, 0.0), Eigen::Quaterniond::Identity());
  EXPECT_THROW(slam.add_sweep(Time::from_seconds(0), broken, {}, {}), std::invalid_argument);
  EXPECT_EQ(slam.add_sweep(Time::from_seconds(1), Rigid3d::identity(), {}, {}), 0u);
  EXPECT_EQ(slam.pose_graph().node_count(), 1u);
}

TEST(GlobalSlam3d, RejectsInconsistentOptions) {
  GlobalSlam3dOptions o = test_options(true);
  o.loop_closure_rotation_weight = 0.0;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
  o = test_options(true);
  o.optimize_every_n_sweeps = 0;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
  o = test_options(true);
  o.search_pool.num_threads = 0;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
