#include "cairn/daemon/live_world_map.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

namespace cairn::daemon {
namespace {

// A 2 x 2 m wall patch at x = 5 m in the world, 0.1 m spacing, seen from T_world_base.
PointCloud wall_in_base(const Rigid3d& T_world_base, double y0) {
  PointCloud c;
  const Rigid3d T_base_world = T_world_base.inverse();
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      const Eigen::Vector3d p_world(5.05, y0 + 0.1 * i + 0.05, 0.05 + 0.1 * j);
      c.push_back((T_base_world * p_world).cast<float>(), 0, 1.0F, 0);
    }
  }
  return c;
}

Rigid3d translation(double x, double y) { return Rigid3d(Eigen::Vector3d(x, y, 0), Eigen::Quaterniond::Identity()); }

// The robot drives along x; sweep k sees its own wall patch (y from 2k). The odometry's y drifts 0.3 m
// per sweep, so in the odometry frame the later patches land beside the truth.
Rigid3d truth(std::size_t k) { return translation(0.5 * static_cast<double>(k), 0); }
Rigid3d odometry(std::size_t k) { return translation(0, 0.3 * static_cast<double>(k)) * truth(k); }
PointCloud sweep(std::size_t k) { return wall_in_base(truth(k), 2.0 * static_cast<double>(k)); }

LiveWorldMapOptions options(bool background) {
  LiveWorldMapOptions o;
  o.chunks.voxels.voxel_size_m = 0.1;
  o.chunks.voxels.min_range_m = 0.0;
  o.chunks.voxels.max_range_m = std::numeric_limits<double>::infinity();
  o.chunks.sweeps_per_chunk = 2;
  o.background = background;
  return o;
}

// The optimised estimate of sweeps 0..n-1: the truth (what a loop closure gives back).
std::vector<Rigid3d> optimised(std::size_t n) {
  std::vector<Rigid3d> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(truth(k));
  return out;
}

// How far the map reaches beyond the true wall points' y extent [0.05, y_max].
double max_y_error(const mapping::VoxelPointCloudAccumulator& map, double y_max) {
  double worst = 0.0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const double y = map.point(i).position_in_map.y();
    worst = std::max({worst, 0.05 - y, y - y_max});
  }
  return worst;
}

bool poll_until_swapped(LiveWorldMap& map) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (map.poll()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

// Sorted copy of a map's points, to compare two maps point by point.
std::vector<std::array<float, 3>> sorted_points(const mapping::VoxelPointCloudAccumulator& map) {
  std::vector<std::array<float, 3>> out;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f p = map.point(i).position_in_map;
    out.push_back({p.x(), p.y(), p.z()});
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(LiveWorldMap, ReassemblyMovesTheLiveMapOntoTheOptimisedPoses) {
  LiveWorldMap map(options(false));
  for (std::size_t k = 0; k < 6; ++k) map.insert(k, sweep(k), odometry(k), Rigid3d());
  // Before the optimisation: the odometry-frame map, sweep 5 1.5 m beside the true wall.
  EXPECT_NEAR(max_y_error(map.map(), 11.95), 1.5, 0.01);

  ASSERT_TRUE(map.request_reassembly(optimised(6)));
  EXPECT_EQ(map.stats().reassemblies, 1U);
  // Chunks of two sweeps keep their internal drift (0.3 m), each placed by its optimised anchor.
  EXPECT_NEAR(max_y_error(map.map(), 11.95), 0.3, 0.01);
  for (std::size_t i = 0; i < map.map().size(); ++i) EXPECT_NEAR(map.map().point(i).position_in_map.x(), 5.05F, 1e-3F);
}

TEST(LiveWorldMap, SweepsAfterAnOptimisationGoInAtTheCorrection) {
  LiveWorldMap map(options(false));
  for (std::size_t k = 0; k < 4; ++k) map.insert(k, sweep(k), odometry(k), Rigid3d());
  ASSERT_TRUE(map.request_reassembly(optimised(4)));
  // The correction at sweep 3: world from odometry frame.
  const Rigid3d T_world_local = truth(3) * odometry(3).inverse();
  map.insert(4, sweep(4), odometry(4), T_world_local);
  // Sweep 4 drifted 0.3 m more than sweep 3: it lands 0.3 m beside the truth, not 1.2 m.
  double worst = 0.0;
  for (std::size_t i = 0; i < map.map().size(); ++i) {
    const double y = map.map().point(i).position_in_map.y();
    if (y > 8.0) worst = std::max(worst, y - 9.95);
  }
  EXPECT_NEAR(worst, 0.3, 0.01);
}

TEST(LiveWorldMap, BackgroundReassemblyEqualsTheInlineOneWithTheSweepsAddedMeanwhile) {
  LiveWorldMap inline_map(options(false));
  LiveWorldMap background(options(true));
  const Rigid3d T_world_local = truth(5) * odometry(5).inverse();
  for (LiveWorldMap* m : {&inline_map, &background}) {
    for (std::size_t k = 0; k < 6; ++k) m->insert(k, sweep(k), odometry(k), Rigid3d());
    ASSERT_TRUE(m->request_reassembly(optimised(6)));
    // Arrive while the background one runs (it is only swapped in by poll()).
    for (std::size_t k = 6; k < 9; ++k) m->insert(k, sweep(k), odometry(k), T_world_local);
  }
  EXPECT_TRUE(background.reassembling());
  EXPECT_FALSE(background.request_reassembly(optimised(9)));  // one at a time
  ASSERT_TRUE(poll_until_swapped(background));
  EXPECT_FALSE(background.reassembling());
  EXPECT_EQ(background.stats().reassemblies, 1U);
  EXPECT_EQ(background.stats().reinserted_sweeps, 3U);
  EXPECT_EQ(sorted_points(background.map()), sorted_points(inline_map.map()));
  EXPECT_NEAR(max_y_error(background.map(), 17.95), 0.9, 0.01);  // sweep 8: 3 sweeps past the correction
}

// The worker finished the assembly and sleeps (caught up) before the sweeps come: poll() right after
// them must wait until the worker has inserted them, not swap in a map without them (it did: the
// sanitizer build's timing lost sweeps this way).
TEST(LiveWorldMap, SweepsQueuedAfterTheWorkerCaughtUpAreInTheSwappedMap) {
  LiveWorldMap inline_map(options(false));
  LiveWorldMap background(options(true));
  const Rigid3d T_world_local = truth(5) * odometry(5).inverse();
  for (LiveWorldMap* m : {&inline_map, &background}) {
    for (std::size_t k = 0; k < 6; ++k) m->insert(k, sweep(k), odometry(k), Rigid3d());
    ASSERT_TRUE(m->request_reassembly(optimised(6)));
    if (m == &background) std::this_thread::sleep_for(std::chrono::milliseconds(300));  // assembled, asleep
    for (std::size_t k = 6; k < 9; ++k) m->insert(k, sweep(k), odometry(k), T_world_local);
  }
  ASSERT_TRUE(poll_until_swapped(background));
  EXPECT_EQ(background.stats().reinserted_sweeps, 3U);
  EXPECT_EQ(sorted_points(background.map()), sorted_points(inline_map.map()));
}

TEST(LiveWorldMap, FinishGivesWhatTheChunkedMapAssembles) {
  LiveWorldMap live(options(true));
  mapping::ChunkedPointCloudMap chunks(options(true).chunks);
  for (std::size_t k = 0; k < 7; ++k) {
    live.insert(k, sweep(k), odometry(k), Rigid3d());
    chunks.insert(k, sweep(k), odometry(k));
  }
  live.insert(std::nullopt, sweep(9), odometry(9), Rigid3d());  // live map only: not in the final map
  ASSERT_TRUE(live.request_reassembly(optimised(7)));  // still running or not: finish() cancels it
  const std::vector<Rigid3d> final_poses = optimised(6);  // sweep 6's chunk has no pose: left out
  live.finish(final_poses);
  EXPECT_FALSE(live.reassembling());
  const mapping::VoxelPointCloudAccumulator expected = chunks.assemble([&](std::size_t a) -> std::optional<Rigid3d> {
    if (a >= final_poses.size()) return std::nullopt;
    return final_poses[a];
  });
  ASSERT_EQ(live.map().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(live.map().point(i).position_in_map, expected.point(i).position_in_map);
  }
  EXPECT_FALSE(live.request_reassembly(final_poses));  // the chunks are gone
  EXPECT_EQ(live.chunk_memory_bytes(), 0U);
}

}  // namespace
}  // namespace cairn::daemon
