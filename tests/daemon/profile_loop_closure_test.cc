// The profile's loop_closure section: its keys, their ranges, and the GlobalSlam3d options cairnd and
// `cairn map` build from it.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/sweep_odometry.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& loop_closure) {
  return cairn::testing::write_test_profile("cairn_profile_loop_closure", name, cairn::testing::imu_only_profile(loop_closure));
}

std::string error_of(const fs::path& path) { return cairn::testing::profile_load_error(path); }

TEST(ProfileLoopClosure, OffByDefault) {
  const RobotProfile p = load_robot_profile(write_profile("default", ""));
  EXPECT_FALSE(p.loop_closure.enabled);
  EXPECT_DOUBLE_EQ(p.loop_closure.live_map_period_s, 15.0);
}

TEST(ProfileLoopClosure, KeysAreReadAndBecomeGlobalSlamOptions) {
  const RobotProfile p = load_robot_profile(write_profile("keys", R"(loop_closure:
  enabled: true
  search_threads: 3
  max_constraint_distance_m: 25
  search_window_xy_m: 4.5
  search_window_z_m: 0.75
  search_window_yaw_deg: 35
  max_mean_abs_tsdf_m: 0.08
  min_overlap_fraction: 0.45
  max_verified_rms_m: 0.12
  min_verified_fraction: 0.6
  huber_scale: 12
  optimize_every_n_sweeps: 7
  live_map_period_s: 4.5
)"));
  const LoopClosureOptions& l = p.loop_closure;
  EXPECT_TRUE(l.enabled);
  EXPECT_EQ(l.search_threads, 3);
  EXPECT_DOUBLE_EQ(l.live_map_period_s, 4.5);
  const mapping::GlobalSlam3dOptions o = global_slam_3d_options(l);
  EXPECT_EQ(o.search_pool.num_threads, 3);
  EXPECT_DOUBLE_EQ(o.max_constraint_distance_m, 25.0);
  EXPECT_DOUBLE_EQ(o.matcher.linear_search_window_xy_m, 4.5);
  EXPECT_DOUBLE_EQ(o.matcher.linear_search_window_z_m, 0.75);
  EXPECT_DOUBLE_EQ(o.matcher.angular_search_window_deg, 35.0);
  EXPECT_DOUBLE_EQ(o.matcher.max_mean_abs_tsdf_m, 0.08);
  EXPECT_DOUBLE_EQ(o.matcher.min_overlap_fraction, 0.45);
  EXPECT_DOUBLE_EQ(o.matcher.max_verified_rms_m, 0.12);
  EXPECT_DOUBLE_EQ(o.matcher.min_verified_fraction, 0.6);
  EXPECT_DOUBLE_EQ(o.pose_graph.huber_scale, 12.0);
  EXPECT_EQ(o.optimize_every_n_sweeps, 7U);
  EXPECT_NO_THROW(mapping::GlobalSlam3d{o});
}

TEST(ProfileLoopClosure, UnknownKeysAndOutOfRangeValuesNameTheLine) {
  const std::string unknown = error_of(write_profile("unknown", "loop_closure:\n  search_window_m: 3\n"));
  EXPECT_NE(unknown.find("search_window_m"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(":9:"), std::string::npos) << unknown;
  const std::string threads = error_of(write_profile("threads", "loop_closure:\n  search_threads: 0\n"));
  EXPECT_NE(threads.find("search_threads"), std::string::npos) << threads;
  const std::string window = error_of(write_profile("window", "loop_closure:\n  search_window_xy_m: 0\n"));
  EXPECT_NE(window.find("search_window_xy_m"), std::string::npos) << window;
  const std::string fraction = error_of(write_profile("fraction", "loop_closure:\n  min_verified_fraction: 1.5\n"));
  EXPECT_NE(fraction.find("min_verified_fraction"), std::string::npos) << fraction;
  const std::string period = error_of(write_profile("period", "loop_closure:\n  live_map_period_s: -1\n"));
  EXPECT_NE(period.find("live_map_period_s"), std::string::npos) << period;
}

}  // namespace
}  // namespace cairn::daemon
