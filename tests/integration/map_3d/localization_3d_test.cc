// Saved 3D map and localisation on a simulated recording: cairn-sim drives the first 30 s of the
// loops-900m course, map_recording_3d maps it with GlobalSlam3d on small submaps (so several finish)
// into a back-end made here whose state is saved after the run (GlobalSlam3d::save, as `cairn map
// --save-state` does); the state file is loaded and the same recording localised in it from a start pose 0.5 m and
// 4 deg off (as `cairn map --load-state F --localize --initial-pose ...`), over the first 24 s (what the
// finished submaps cover). The localised trajectory must lie on the mapped one (the offset removed)
// and be as close to the ground truth.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "cairn/mapping/slam3d/global_slam_3d_state_file.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("cairn_localization_3d_" + std::to_string(::getpid()));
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

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(Localization3d, LocalisesARecordingInItsSavedMapFromAnOffsetStart) {
  const fs::path dir = scratch_dir();
  const fs::path recording = dir / "loops.mcap";
  const fs::path ground_truth = dir / "loops.tum";
  const fs::path state_file = dir / "loops.state";
  const std::string command = std::string("\"") + CAIRN_SIM_BINARY + "\" \"" + CAIRN_SOURCE_DIR +
                              "/tools/sim/scenarios/loops-900m.yaml\" --seed 1 --duration 30 --record \"" +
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
  mapping::GlobalSlam3dOptions slam = daemon::global_slam_3d_options(profile.loop_closure);
  slam.lockstep = true;
  mapping::GlobalSlam3d mapper(slam);
  options.back_end = &mapper;
  const Result<daemon::RecordingMapper3dResult> mapped = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(mapped.ok()) << mapped.error().message;
  const auto save_start = std::chrono::steady_clock::now();
  const Result<void> saved = mapper.save(state_file);
  const double save_s = seconds_since(save_start);
  ASSERT_TRUE(saved) << saved.error().message;

  const auto load_start = std::chrono::steady_clock::now();
  Result<mapping::GlobalSlam3dState> state = mapping::load_global_slam_3d_state(state_file);
  const double load_s = seconds_since(load_start);
  ASSERT_TRUE(state) << state.error().message;
  std::size_t stored = 0;
  for (const mapping::GlobalSlam3dState::Submap& m : state->submaps) {
    stored += m.map_state == mapping::SubmapMapState3d::kStored ? 1 : 0;
  }
  ASSERT_GE(stored, 2U);
  EXPECT_EQ(state->sweeps.size(), mapped->sweep_poses.size());

  slam.mode = mapping::GlobalSlam3dMode::kLocalization;
  const Rigid3d offset = Rigid3d::from_translation_rpy({0.4, -0.3, 0.0}, 0.0, 0.0, 4.0 * std::numbers::pi / 180.0);
  slam.initial_T_world_local = offset;
  const std::unique_ptr<mapping::GlobalSlam3d> localiser = mapping::GlobalSlam3d::from_state(std::move(*state), slam);
  options.back_end = localiser.get();
  // The part of the course the finished (stored) submaps cover: beyond it only the saved-active ones
  // saw the corridor, and a sweep there matched to the newest finished submap with little overlap can
  // slide along the corridor.
  options.duration_limit_s = 24.0;
  const Result<daemon::RecordingMapper3dResult> localised = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(localised.ok()) << localised.error().message;
  ASSERT_TRUE(localised->loop_closure.has_value());
  const mapping::GlobalSlam3dStatistics& s = *localised->loop_closure;
  ASSERT_GT(localised->sweep_poses.size(), 15U);
  ASSERT_LT(localised->sweep_poses.size(), mapped->sweep_poses.size());

  double worst_to_map_m = 0.0;
  for (std::size_t i = 0; i < localised->sweep_poses.size(); ++i) {
    worst_to_map_m = std::max(worst_to_map_m, (localised->sweep_poses[i].T_world_sensor.translation() -
                                               mapped->sweep_poses[i].T_world_sensor.translation())
                                                  .norm());
  }
  const double mapped_ate = ate_rmse(mapped->sweep_poses, *reference);
  const double localised_ate = ate_rmse(localised->sweep_poses, *reference);
  std::printf("state %ju bytes, save %.3f s, load %.3f s; %zu sweeps localised, %zu searched, %zu matched, %zu "
              "relocalisations; worst distance to the mapped poses %.3f m; ATE rmse mapped %.3f m, localised %.3f m; "
              "wall %.1f s\n",
              static_cast<std::uintmax_t>(fs::file_size(state_file)), save_s, load_s, s.localization_sweeps,
              s.localization_searched_sweeps, s.localization_matched_sweeps, s.relocalizations, worst_to_map_m,
              mapped_ate, localised_ate, localised->wall_time_s);
  EXPECT_EQ(s.localization_sweeps, localised->sweep_poses.size());
  EXPECT_GT(s.localization_matched_sweeps, 0U);
  EXPECT_LT(worst_to_map_m, 0.15);  // the 0.5 m / 4 deg start offset is gone
  const mapping::Trajectory3d mapped_part(mapped->sweep_poses.begin(),
                                          mapped->sweep_poses.begin() + static_cast<std::ptrdiff_t>(localised->sweep_poses.size()));
  EXPECT_LE(localised_ate, ate_rmse(mapped_part, *reference) + 0.05);
  fs::remove_all(dir);
}

// Continuing a saved map (as `cairn map REC --load-state F` after `cairn map REC --duration-s 12
// --save-state F`): the first 12 s of a 30 s recording are mapped and saved, the state is loaded and
// the whole recording mapped again into it (the sweeps the state holds are skipped as back-end input).
// The trajectory must hold the loaded sweeps and then the new ones, and lie near the one of an
// uninterrupted run (both lockstep): not bit-identical, since the first run ended with a partial sweep
// (an extra graph node, which also shifts the every-n-th-sweep search schedule after it) and a final
// solve at the cut that the uninterrupted run does not have; so the difference is bounded, tightly
// up to the cut, loosely after it, and the continued map must be no worse against the ground truth.
TEST(Map3dContinuation, ContinuedMapMatchesAnUninterruptedRun) {
  const fs::path dir = scratch_dir();
  const fs::path recording = dir / "loops.mcap";
  const fs::path ground_truth = dir / "loops.tum";
  const fs::path state_file = dir / "first.state";
  const std::string command = std::string("\"") + CAIRN_SIM_BINARY + "\" \"" + CAIRN_SOURCE_DIR +
                              "/tools/sim/scenarios/loops-900m.yaml\" --seed 1 --duration 30 --record \"" +
                              recording.string() + "\" --ground-truth \"" + ground_truth.string() + "\" > \"" +
                              (dir / "sim.log").string() + "\" 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  const daemon::RobotProfile profile =
      daemon::load_robot_profile(fs::path(CAIRN_SOURCE_DIR) / "config/profiles/sim.yaml");
  daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
  options.lio.submaps.insertions_per_submap = 8;  // a finished submap every ~4 s of this 1 Hz sweep
  options.map_dir = dir / "map";
  mapping::GlobalSlam3dOptions slam = daemon::global_slam_3d_options(profile.loop_closure);
  slam.lockstep = true;

  mapping::GlobalSlam3d uninterrupted_slam(slam);
  options.back_end = &uninterrupted_slam;
  const Result<daemon::RecordingMapper3dResult> uninterrupted = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(uninterrupted.ok()) << uninterrupted.error().message;

  mapping::GlobalSlam3d first_slam(slam);
  options.back_end = &first_slam;
  options.duration_limit_s = 12.0;
  const Result<daemon::RecordingMapper3dResult> first = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(first.ok()) << first.error().message;
  ASSERT_TRUE(first_slam.save(state_file));

  Result<std::unique_ptr<mapping::GlobalSlam3d>> loaded = mapping::GlobalSlam3d::load(state_file, slam);
  ASSERT_TRUE(loaded) << loaded.error().message;
  options.back_end = loaded->get();
  options.duration_limit_s.reset();
  const Result<daemon::RecordingMapper3dResult> continued = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(continued.ok()) << continued.error().message;
  ASSERT_TRUE(continued->loop_closure.has_value());
  const mapping::GlobalSlam3dStatistics& s = *continued->loop_closure;

  // Skipped: every sweep of the first run but (at most) its last, partial one.
  const std::size_t first_sweeps = first->sweep_poses.size();
  EXPECT_EQ(s.loaded_sweeps, first_sweeps);
  EXPECT_GE(continued->skipped_sweeps + 1, first_sweeps);
  EXPECT_LE(continued->skipped_sweeps, first_sweeps);
  EXPECT_EQ(continued->sweeps, uninterrupted->sweeps);
  EXPECT_EQ(continued->sweep_poses.size(), first_sweeps + continued->sweeps - continued->skipped_sweeps);
  EXPECT_EQ(continued->unplaced_imu_rate_poses, 0U);
  EXPECT_GT(continued->map_points, 10000U);
  for (std::size_t i = 0; i < first_sweeps; ++i) {
    ASSERT_EQ(continued->sweep_poses[i].stamp, first->sweep_poses[i].stamp) << i;  // the loaded sweeps first
  }
  for (std::size_t i = 1; i < continued->sweep_poses.size(); ++i) {
    ASSERT_LT(continued->sweep_poses[i - 1].stamp, continued->sweep_poses[i].stamp) << i;
  }

  // Same stamps as the uninterrupted run (but the first run's partial last sweep), poses close.
  std::size_t common = 0;
  double worst_m = 0.0;
  double worst_deg = 0.0;
  double worst_before_cut_m = 0.0;
  double worst_before_cut_deg = 0.0;
  std::size_t j = 0;
  for (const mapping::StampedPose3d& p : uninterrupted->sweep_poses) {
    while (j < continued->sweep_poses.size() && continued->sweep_poses[j].stamp < p.stamp) ++j;
    if (j == continued->sweep_poses.size() || continued->sweep_poses[j].stamp != p.stamp) continue;
    ++common;
    const Rigid3d d = p.T_world_sensor.inverse() * continued->sweep_poses[j].T_world_sensor;
    const double m = d.translation().norm();
    const double deg = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / std::numbers::pi;
    worst_m = std::max(worst_m, m);
    worst_deg = std::max(worst_deg, deg);
    if (p.stamp <= first->sweep_poses.back().stamp) {
      worst_before_cut_m = std::max(worst_before_cut_m, m);
      worst_before_cut_deg = std::max(worst_before_cut_deg, deg);
    }
  }
  const Result<mapping::Trajectory3d> reference = mapping::read_tum_trajectory_file(ground_truth.string());
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  const double uninterrupted_ate = ate_rmse(uninterrupted->sweep_poses, *reference);
  const double continued_ate = ate_rmse(continued->sweep_poses, *reference);
  std::printf("%zu sweeps uninterrupted, %zu loaded + %zu new (%zu skipped); %zu common stamps, worst difference "
              "%.4f m / %.4f deg (up to the cut %.4f m / %.4f deg); ATE rmse uninterrupted %.3f m, continued %.3f m; "
              "%zu accepted, %zu optimisations\n",
              uninterrupted->sweep_poses.size(), first_sweeps, continued->sweep_poses.size() - first_sweeps,
              continued->skipped_sweeps, common, worst_m, worst_deg, worst_before_cut_m, worst_before_cut_deg,
              uninterrupted_ate, continued_ate, s.accepted, s.optimizations);
  EXPECT_GE(common + 1, uninterrupted->sweep_poses.size());
  // Measured (seed 1): 0.042 m / 0.10 deg up to the cut (the first run's final solve there), 0.33 m /
  // 5.3 deg at the end, where the uninterrupted run is the worse one (ATE 0.079 m vs 0.016 m).
  EXPECT_LT(worst_before_cut_m, 0.08);
  EXPECT_LT(worst_before_cut_deg, 0.3);
  EXPECT_LT(worst_m, 0.5);
  EXPECT_LT(worst_deg, 8.0);
  EXPECT_LT(continued_ate, 0.1);
  EXPECT_LE(continued_ate, uninterrupted_ate + 0.02);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn
