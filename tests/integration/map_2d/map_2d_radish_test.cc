// Maps the smallest shared Radish log (aces, 440 scans) with the committed laser-2d SLAM parameters in
// lockstep, as it is and with its odometry degraded (3 % scale error, 1 deg/m heading bias), and
// bounds the error against the reference (the FLASER pose fields, which the SLAM never reads):
// ATE after SE(2) alignment and the mean relative error over 1 and 10 scans. The bounds are the
// measured values with margin (see the printed figures), far below what odometry alone scores on the
// degraded log. Also checks that two lockstep runs give the same trajectory.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cairn/drivers/carmen/carmen_log_reader.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/odometry_degradation.h"
#include "cairn/mapping/evaluation/relative_pose_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam2d/slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"

namespace cairn {
namespace {

using mapping::Trajectory2d;

struct Scores {
  double ate_rmse_m = 0.0;
  double rel1_mean_m = 0.0;
  double rel10_mean_m = 0.0;
};

Scores score(const Trajectory2d& estimate, const Trajectory2d& reference) {
  const mapping::Trajectory3d est = mapping::to_trajectory_3d(estimate);
  const mapping::Trajectory3d ref = mapping::to_trajectory_3d(reference);
  Scores s;
  mapping::AbsoluteTrajectoryErrorOptions ate;
  ate.association.mode = mapping::TrajectoryAssociation::kByIndex;
  const auto a = mapping::absolute_trajectory_error(est, ref, ate);
  EXPECT_TRUE(a.ok());
  if (a.ok()) s.ate_rmse_m = a->translation_m.rmse;
  for (const std::size_t delta : {1U, 10U}) {
    mapping::RelativePoseErrorOptions rpe;
    rpe.association.mode = mapping::TrajectoryAssociation::kByIndex;
    rpe.delta = delta;
    const auto r = mapping::relative_pose_error(est, ref, rpe);
    EXPECT_TRUE(r.ok());
    if (r.ok()) (delta == 1 ? s.rel1_mean_m : s.rel10_mean_m) = r->translation_m.mean;
  }
  return s;
}

std::string log_path(const std::string& name) {
  return std::string(CAIRN_SHARED_DATA_DIR) + "/radish-corrected-carmen-2d/" + name + "-corrected.log.gz";
}

mapping::Slam2dOptions committed_options() {
  return mapping::load_slam2d_options(std::string(CAIRN_SOURCE_DIR) + "/config/slam2d/laser-2d.yaml");
}

struct MapRun {
  Trajectory2d estimate;
  Trajectory2d odometry;
  Trajectory2d reference;
  mapping::Slam2dStatistics stats;
  double wall_s = 0.0;
};

MapRun map_log(const drivers::CarmenLog& log, const std::vector<Rigid2d>& odometry_poses,
            const mapping::Slam2dOptions& options) {
  MapRun run;
  const auto start = std::chrono::steady_clock::now();
  mapping::Slam2d slam(options);
  std::vector<Rigid2d> odometry_at_scan;
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const std::size_t before = log.odometry_before_scan[i];
    odometry_at_scan.push_back(before == 0 ? Rigid2d::identity() : odometry_poses[before - 1]);
    slam.add_scan(log.scans[i].scan, odometry_at_scan.back());
  }
  slam.finish();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::vector<Rigid2d> poses = slam.trajectory();
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    run.estimate.push_back({log.scans[i].scan.stamp, poses[i]});
    run.odometry.push_back({log.scans[i].scan.stamp, odometry_at_scan[i]});
    run.reference.push_back({log.scans[i].scan.stamp, log.scans[i].laser_pose});
  }
  run.stats = slam.statistics();
  return run;
}

void print(const std::string& label, const MapRun& run) {
  const Scores slam = score(run.estimate, run.reference);
  const Scores odom = score(run.odometry, run.reference);
  std::printf("%-22s SLAM ATE %.3f m rel1 %.3f m rel10 %.3f m | odometry ATE %.3f rel1 %.3f rel10 %.3f | %zu submaps, "
              "%zu loop closures, %zu/%zu matched, %.2f s\n",
              label.c_str(), slam.ate_rmse_m, slam.rel1_mean_m, slam.rel10_mean_m, odom.ate_rmse_m, odom.rel1_mean_m,
              odom.rel10_mean_m, run.stats.submaps, run.stats.loop_closures, run.stats.matched_scans, run.stats.scans,
              run.wall_s);
}

std::vector<Rigid2d> raw_odometry(const drivers::CarmenLog& log) {
  std::vector<Rigid2d> poses;
  for (const drivers::CarmenOdometry& o : log.odometry) poses.push_back(o.pose);
  return poses;
}

std::vector<Rigid2d> degraded_odometry(const drivers::CarmenLog& log) {
  mapping::OdometryDegradationOptions o;
  o.scale_error = 0.03;
  o.heading_bias_deg_per_m = 1.0;
  return mapping::degrade_odometry(raw_odometry(log), o);
}

TEST(Map2dRadish, AcesLockstepStaysWithinItsErrorBoundsAsIsAndDegraded) {
  const std::string path = log_path("aces");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto log = drivers::read_carmen_log(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  const mapping::Slam2dOptions options = committed_options();
  ASSERT_TRUE(options.loop_closure.deterministic);

  const MapRun as_is = map_log(*log, raw_odometry(*log), options);
  print("aces", as_is);
  // Measured with the committed parameters: ATE 0.098 m, rel1 0.044 m, rel10 0.076 m (issue goal on
  // the degraded log: ATE <= 0.2 m, rel10 <= 0.1 m).
  const Scores s = score(as_is.estimate, as_is.reference);
  EXPECT_LT(s.ate_rmse_m, 0.2);
  EXPECT_LT(s.rel1_mean_m, 0.06);
  EXPECT_LT(s.rel10_mean_m, 0.1);
  EXPECT_GT(as_is.stats.wide_rotation_adopted, 0U);  // aces' odometry gets some in-place turns far wrong
  EXPECT_GT(as_is.stats.loop_closures, 0U);

  const MapRun degraded = map_log(*log, degraded_odometry(*log), options);
  print("aces degraded", degraded);
  const Scores d = score(degraded.estimate, degraded.reference);
  const Scores odom = score(degraded.odometry, degraded.reference);
  EXPECT_GT(odom.ate_rmse_m, 1.0);  // the degraded odometry alone is off by metres (29 m)
  // Measured: ATE 0.092 m, rel1 0.041 m, rel10 0.075 m.
  EXPECT_LT(d.ate_rmse_m, 0.2);
  EXPECT_LT(d.rel1_mean_m, 0.06);
  EXPECT_LT(d.rel10_mean_m, 0.1);
}

TEST(Map2dRadish, LockstepRunsAreReproducible) {
  const std::string path = log_path("aces");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  auto log = drivers::read_carmen_log(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  log->scans.resize(200);  // enough for several finished submaps and searches
  log->odometry_before_scan.resize(200);
  const mapping::Slam2dOptions options = committed_options();
  const MapRun a = map_log(*log, degraded_odometry(*log), options);
  const MapRun b = map_log(*log, degraded_odometry(*log), options);
  ASSERT_EQ(a.estimate.size(), b.estimate.size());
  for (std::size_t i = 0; i < a.estimate.size(); ++i) {
    EXPECT_EQ(a.estimate[i].T_world_sensor.translation(), b.estimate[i].T_world_sensor.translation()) << i;
  }
}

// Every shared log, as is and degraded (tuning aid; run with --gtest_also_run_disabled_tests; the
// environment variable CAIRN_SLAM2D_CONFIG names another parameter file, CAIRN_SLAM2D_LOG one log).
TEST(Map2dRadish, DISABLED_AllLogs) {
  const char* config = std::getenv("CAIRN_SLAM2D_CONFIG");
  const char* only = std::getenv("CAIRN_SLAM2D_LOG");
  const mapping::Slam2dOptions options = config != nullptr ? mapping::load_slam2d_options(config) : committed_options();
  for (const char* name : {"aces", "csail", "intel", "freiburg-079"}) {
    if (only != nullptr && std::string(only) != name) continue;
    const std::string path = log_path(name);
    if (!std::filesystem::exists(path)) continue;
    const auto log = drivers::read_carmen_log(path);
    ASSERT_TRUE(log.ok());
    print(name, map_log(*log, raw_odometry(*log), options));
    print(std::string(name) + " degraded", map_log(*log, degraded_odometry(*log), options));
  }
}

}  // namespace
}  // namespace cairn
