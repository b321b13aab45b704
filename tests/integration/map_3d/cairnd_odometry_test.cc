// cairnd runs the odometry itself (issue 6 item 6): a lockstep replay of a simulated ramps recording
// with the sim profile registers every sweep, writes trajectory.tum and a map placed by the odometry,
// is deterministic, agrees with the offline `cairn map` pipeline on the same recording, and follows the
// simulator's ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "process_runner.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;
using cairn::testing::fresh_temp_dir;
using cairn::testing::read_file;
using cairn::testing::run_to_completion;

const fs::path kSource = CAIRN_SOURCE_DIR;
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";

// Measured on ramps, seed 1, 6 s: ATE (SE(3) alignment, sweep-end poses) 0.044 m RMSE, as the
// offline pipeline; the offline and daemon poses agree to < 1 mm. Bounds with margin.
constexpr double kAteRmseBoundM = 0.1;
constexpr double kOfflineAgreementM = 0.02;
constexpr double kOfflineAgreementDeg = 0.5;

class CairndOdometry : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fresh_temp_dir("cairnd_odometry"));
    recording_ = *dir_ / "ramps.mcap";
    ground_truth_ = *dir_ / "ramps.tum";
    ASSERT_EQ(run_to_completion({CAIRN_SIM_BINARY, (kSource / "tools/sim/scenarios/ramps.yaml").string(), "--seed", "1",
                                 "--duration", "6", "--record", recording_.string(), "--ground-truth",
                                 ground_truth_.string()},
                                *dir_ / "sim"),
              0);
  }
  // ctest runs each test in its own process: a test replays only what it needs.
  static void replay(const char* run, const char* mode = "--lockstep",
                     const fs::path& profile = kSource / "config/profiles/sim.yaml") {
    const fs::path out = *dir_ / run;
    fs::create_directories(out);
    ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", profile.string(),
                                 "--replay", recording_.string(), mode, "--output-dir", out.string()},
                                out / "cairnd"),
              0)
        << read_file(out / "cairnd.stderr");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static mapping::Trajectory3d trajectory(const char* run) {
    const Result<mapping::Trajectory3d> t = mapping::read_tum_trajectory_file((*dir_ / run / "trajectory.tum").string());
    EXPECT_TRUE(t.ok()) << t.error().message;
    return t.ok() ? *t : mapping::Trajectory3d{};
  }
  static inline fs::path* dir_ = nullptr;
  static inline fs::path recording_, ground_truth_;
};

TEST_F(CairndOdometry, RegistersEverySweepMapsItAtItsOdometryPoseAndRepeatsExactly) {
  ASSERT_NO_FATAL_FAILURE(replay("a"));
  ASSERT_NO_FATAL_FAILURE(replay("b"));
  EXPECT_EQ(read_file(*dir_ / "a" / "trajectory.tum"), read_file(*dir_ / "b" / "trajectory.tum"));
  EXPECT_EQ(read_file(*dir_ / "a" / "map.ply"), read_file(*dir_ / "b" / "map.ply"));
  const nlohmann::json s = nlohmann::json::parse(read_file(*dir_ / "a" / "summary.json"));
  ASSERT_TRUE(s.contains("odometry")) << s.dump(2);
  const auto& lidar = s["odometry"]["lidar"];
  EXPECT_TRUE(s["odometry"]["wheel_inertial"]["initialised"].get<bool>());
  EXPECT_GE(lidar["sweeps_queued"].get<int>(), 4);
  // The first sweep has nothing to match against; every later one is registered.
  EXPECT_EQ(lidar["sweeps_registered"].get<int>(), lidar["sweeps_queued"].get<int>() - 1);
  EXPECT_EQ(lidar["sweeps_rejected"].get<int>(), 0);
  // The IMU covered every sweep but perhaps the last, flushed at the end of the stream.
  EXPECT_LE(lidar["sweeps_forced"].get<int>(), 1);
  EXPECT_EQ(s["map"]["sweeps_at_odometry_pose"].get<int>(), lidar["sweeps_queued"].get<int>());
  EXPECT_EQ(s["odometry"]["trajectory"], "trajectory.tum");
  EXPECT_EQ(trajectory("a").size(), lidar["sweeps_queued"].get<std::size_t>());
  EXPECT_GT(s["map"]["voxels"].get<int>(), 10000);
}

// The sim profile with loop_closure.enabled: cairnd runs GlobalSlam3d on its mapping thread (lockstep
// here), reports it in summary.json and writes the optimised trajectory beside the odometry's. Six
// seconds finish no submap, so nothing is searched and the optimised poses are the odometry's.
TEST_F(CairndOdometry, RunsLoopClosureWhenTheProfileEnablesIt) {
  std::string text = read_file(kSource / "config/profiles/sim.yaml");
  const std::string off = "loop_closure:\n  enabled: false";
  const std::size_t at = text.find(off);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, off.size(), "loop_closure:\n  enabled: true");
  const fs::path profile = *dir_ / "sim-loop-closure.yaml";
  std::ofstream(profile) << text;
  ASSERT_NO_FATAL_FAILURE(replay("lc", "--lockstep", profile));
  const nlohmann::json s = nlohmann::json::parse(read_file(*dir_ / "lc" / "summary.json"));
  ASSERT_TRUE(s.contains("loop_closure")) << s.dump(2);
  const auto& lc = s["loop_closure"];
  EXPECT_EQ(lc["sweeps"].get<int>(), s["odometry"]["lidar"]["sweeps_queued"].get<int>());
  EXPECT_GE(lc["submaps"].get<int>(), 1);
  EXPECT_EQ(lc["accepted"].get<int>(), 0);
  const mapping::Trajectory3d odometry = trajectory("lc");
  const Result<mapping::Trajectory3d> optimized =
      mapping::read_tum_trajectory_file((*dir_ / "lc" / "trajectory_optimized.tum").string());
  ASSERT_TRUE(optimized.ok()) << optimized.error().message;
  ASSERT_EQ(optimized->size(), odometry.size());
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    EXPECT_EQ(optimized->at(i).stamp, odometry[i].stamp);
    EXPECT_LT((optimized->at(i).T_world_sensor.translation() - odometry[i].T_world_sensor.translation()).norm(), 1e-6);
  }
  EXPECT_TRUE(fs::exists(*dir_ / "lc" / "map.ply"));
  EXPECT_GT(s["map"]["voxels"].get<int>(), 10000);
}

// At maximum speed the decoders outrun the odometry: back pressure must hold the replay, never drop, and
// every sweep still reaches the map at its odometry pose.
TEST_F(CairndOdometry, MaxSpeedReplayDropsNothingAndMapsEverySweep) {
  ASSERT_NO_FATAL_FAILURE(replay("fast", "--max-speed"));
  const nlohmann::json s = nlohmann::json::parse(read_file(*dir_ / "fast" / "summary.json"));
  for (const auto& [name, q] : s["queues"].items()) EXPECT_EQ(q["dropped"].get<int>(), 0) << name;
  const int decoded = s["lidar"]["decode.vlp16"]["sweeps"].get<int>();
  EXPECT_GE(decoded, 5);
  EXPECT_EQ(s["map"]["sweeps"].get<int>(), decoded);
  // The IMU thread may start a little behind the lidar: at most the first sweep before initialisation.
  EXPECT_LE(s["map"]["sweeps_at_origin"].get<int>(), 1);
  EXPECT_EQ(s["map"]["sweeps_at_origin"].get<int>() + s["map"]["sweeps_at_odometry_pose"].get<int>(), decoded);
}

TEST_F(CairndOdometry, AgreesWithTheOfflinePipelineAndFollowsTheGroundTruth) {
  ASSERT_NO_FATAL_FAILURE(replay("a"));
  const daemon::RobotProfile profile = daemon::load_robot_profile(kSource / "config/profiles/sim.yaml");
  daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
  options.poses_at_imu_rate = false;
  const Result<daemon::RecordingMapper3dResult> offline = daemon::map_recording_3d(recording_, profile, options);
  ASSERT_TRUE(offline.ok()) << offline.error().message;

  const mapping::Trajectory3d online = trajectory("a");
  ASSERT_GE(online.size(), 4U);
  std::size_t compared = 0;
  for (const mapping::StampedPose3d& p : online) {
    for (const mapping::StampedPose3d& q : offline->sweep_poses) {
      if (std::abs((p.stamp - q.stamp).to_seconds()) > 0.005) continue;
      ++compared;
      EXPECT_LT((p.T_world_sensor.translation() - q.T_world_sensor.translation()).norm(), kOfflineAgreementM)
          << "at " << p.stamp.to_seconds();
      EXPECT_LT(p.T_world_sensor.rotation().angularDistance(q.T_world_sensor.rotation()) * 180.0 / M_PI,
                kOfflineAgreementDeg)
          << "at " << p.stamp.to_seconds();
    }
  }
  EXPECT_GE(compared, online.size() - 1);

  const Result<mapping::Trajectory3d> reference = mapping::read_tum_trajectory_file(ground_truth_.string());
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  mapping::AbsoluteTrajectoryErrorOptions ate;
  ate.association.mode = mapping::TrajectoryAssociation::kByStamp;
  ate.alignment = mapping::AlignmentKind::kSe3;
  const Result<mapping::AbsoluteTrajectoryError> e = mapping::absolute_trajectory_error(online, *reference, ate);
  ASSERT_TRUE(e.ok()) << e.error().message;
  std::printf("cairnd odometry ATE over %zu sweep poses: translation RMSE %.3f max %.3f m, rotation RMSE %.2f deg\n",
              online.size(), e->translation_m.rmse, e->translation_m.max, e->rotation_deg.rmse);
  EXPECT_LT(e->translation_m.rmse, kAteRmseBoundM);
}

}  // namespace
}  // namespace cairn
