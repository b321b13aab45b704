// Loop closure on a simulated recording: cairn-sim drives the first minute of the loops-900m course
// (up the building's west side and back past the start), the recording is mapped twice with
// map_recording_3d — odometry only, and with GlobalSlam3d on small submaps so several are finished
// before the robot passes the start again — and the loop-closed trajectory must have found loop
// closures, stay close to the ground truth and be no worse than the odometry alone.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/point_cloud_ply.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("cairn_loop_closure_3d_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

double ate_rmse(const mapping::Trajectory3d& estimate, const mapping::Trajectory3d& reference) {
  mapping::AbsoluteTrajectoryErrorOptions o;
  o.association.mode = mapping::TrajectoryAssociation::kByStamp;
  o.alignment = mapping::AlignmentKind::kSe3;
  const Result<mapping::AbsoluteTrajectoryError> e = mapping::absolute_trajectory_error(estimate, reference, o);
  EXPECT_TRUE(e.ok()) << e.error().message;
  return e ? e->translation_m.rmse : 1e9;
}

TEST(LoopClosure3d, FindsLoopClosuresOnARevisitAndKeepsTheTrajectoryOnTheGroundTruth) {
  const fs::path dir = scratch_dir();
  const fs::path recording = dir / "loops.mcap";
  const fs::path ground_truth = dir / "loops.tum";
  const std::string command = std::string("\"") + CAIRN_SIM_BINARY + "\" \"" + CAIRN_SOURCE_DIR +
                              "/tools/sim/scenarios/loops-900m.yaml\" --seed 1 --duration 50 --record \"" +
                              recording.string() + "\" --ground-truth \"" + ground_truth.string() + "\" > \"" +
                              (dir / "sim.log").string() + "\" 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Result<mapping::Trajectory3d> reference = mapping::read_tum_trajectory_file(ground_truth.string());
  ASSERT_TRUE(reference.ok()) << reference.error().message;

  const daemon::RobotProfile profile =
      daemon::load_robot_profile(fs::path(CAIRN_SOURCE_DIR) / "config/profiles/sim.yaml");
  daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
  options.poses_at_imu_rate = false;
  options.lio.submaps.insertions_per_submap = 8;  // a finished submap every ~4 s of this 1 Hz sweep
  const Result<daemon::RecordingMapper3dResult> odometry = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(odometry.ok()) << odometry.error().message;

  options.loop_closure = daemon::global_slam_3d_options(profile.loop_closure);
  options.map_dir = dir / "map";
  const Result<daemon::RecordingMapper3dResult> closed = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(closed.ok()) << closed.error().message;
  ASSERT_TRUE(closed->loop_closure.has_value());
  const mapping::GlobalSlam3dStatistics& s = *closed->loop_closure;
  ASSERT_EQ(closed->sweep_poses.size(), odometry->sweep_poses.size());

  const double odometry_ate = ate_rmse(odometry->sweep_poses, *reference);
  const double closed_ate = ate_rmse(closed->sweep_poses, *reference);
  std::printf("%zu sweeps, %zu submaps, %zu searches, %zu accepted, %zu optimisations; ATE rmse odometry %.3f m, "
              "loop-closed %.3f m; wall %.1f s for %.1f s\n",
              s.sweeps, s.submaps, s.searches, s.accepted, s.optimizations, odometry_ate, closed_ate,
              closed->wall_time_s, closed->recording_duration_s);
  EXPECT_EQ(s.sweeps, closed->sweeps);
  EXPECT_GT(s.searches, 0U);
  EXPECT_GE(s.accepted, 1U);
  EXPECT_GE(s.optimizations, 1U);
  EXPECT_LT(closed_ate, 0.3);
  EXPECT_LE(closed_ate, odometry_ate * 1.25 + 0.02);
  // The map assembled from the chunks at the optimised poses.
  EXPECT_GT(closed->map_points, 10000U);
  EXPECT_EQ(mapping::read_ply(options.map_dir / "map.ply").size(), closed->map_points);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn
