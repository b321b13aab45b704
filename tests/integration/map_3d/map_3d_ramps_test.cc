// 3D odometry of a simulated recording: cairn-sim drives the ramps course (pitching over ramp crests)
// for 6 s, the recording is mapped with map_recording_3d (WIO + continuous-time LIO), and the relative
// pose error over 0.5 s windows against the simulator's ground truth must stay within bounds.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/mapping/evaluation/relative_pose_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/point_cloud_ply.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

// Measured on ramps, seed 1, 6 s, continuous time: translation median 0.81 cm, p95 8.7 cm, max 19.9 cm
// (the worst windows are the first second, while the WIO, initialised in motion, converges); rotation
// median 0.21 deg. Bounds with margin.
constexpr double kMedianTranslationBoundM = 0.03;
constexpr double kP95TranslationBoundM = 0.15;
constexpr double kMedianRotationBoundDeg = 1.0;

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("cairn_map_3d_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(Map3dRamps, ContinuousTimeOdometryFollowsTheGroundTruthOverHalfSecondWindows) {
  const fs::path dir = scratch_dir();
  const fs::path recording = dir / "ramps.mcap";
  const fs::path ground_truth = dir / "ramps.tum";
  const std::string command = std::string("\"") + CAIRN_SIM_BINARY + "\" \"" + CAIRN_SOURCE_DIR +
                              "/tools/sim/scenarios/ramps.yaml\" --seed 1 --duration 6 --record \"" +
                              recording.string() + "\" --ground-truth \"" + ground_truth.string() + "\" > \"" +
                              (dir / "sim.log").string() + "\" 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  const daemon::RobotProfile profile =
      daemon::load_robot_profile(fs::path(CAIRN_SOURCE_DIR) / "config/profiles/sim.yaml");
  daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
  options.map_dir = dir / "map";
  const Result<daemon::RecordingMapper3dResult> r = daemon::map_recording_3d(recording, profile, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GE(r->sweeps, 4U);
  EXPECT_GE(r->registered_sweeps, r->sweeps - 1);
  EXPECT_EQ(r->decode_errors, 0U);
  EXPECT_GT(r->map_points, 1000U);
  EXPECT_EQ(mapping::read_ply(options.map_dir / "map.ply").size(), r->map_points);
  // The 2D slice of the hall: a map_server image + YAML, the size the mapper reported.
  EXPECT_GT(r->slice_cells[0], 50U);
  EXPECT_GT(r->slice_cells[1], 50U);
  std::ifstream png(options.map_dir / "occupancy.png", std::ios::binary);
  std::string head(24, '\0');
  ASSERT_TRUE(png.read(head.data(), 24));
  EXPECT_EQ(head.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto be32 = [&head](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(head[at + i]);
    return v;
  };
  EXPECT_EQ(be32(16), r->slice_cells[0]);
  EXPECT_EQ(be32(20), r->slice_cells[1]);
  EXPECT_TRUE(fs::exists(options.map_dir / "occupancy.yaml"));

  const Result<mapping::Trajectory3d> reference = mapping::read_tum_trajectory_file(ground_truth.string());
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  mapping::RelativePoseErrorOptions rpe;
  rpe.association.mode = mapping::TrajectoryAssociation::kByStamp;
  rpe.window_s = 0.5;
  const Result<mapping::RelativePoseError> e = mapping::relative_pose_error(r->imu_rate_poses, *reference, rpe);
  ASSERT_TRUE(e.ok()) << e.error().message;
  std::printf("RPE 0.5 s over %zu pairs: translation median %.4f p95 %.4f max %.4f m; rotation median %.3f p95 %.3f "
              "max %.3f deg; %zu sweeps, wall %.2f s for %.2f s\n",
              e->pairs, e->translation_m.median, e->translation_m.p95, e->translation_m.max, e->rotation_deg.median,
              e->rotation_deg.p95, e->rotation_deg.max, r->sweeps, r->wall_time_s, r->recording_duration_s);
  EXPECT_GE(e->pairs, 200U);
  EXPECT_LT(e->translation_m.median, kMedianTranslationBoundM);
  EXPECT_LT(e->translation_m.p95, kP95TranslationBoundM);
  EXPECT_LT(e->rotation_deg.median, kMedianRotationBoundDeg);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn
