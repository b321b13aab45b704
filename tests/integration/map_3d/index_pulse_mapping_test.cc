// The actuator angle from GPIO index pulses end to end (issue 5 item 4): cairn-sim records 6 s of the
// ramps course with config/profiles/sim-index.yaml (one GPIO edge record per actuator turn) while the
// actuator speed varies by a few per cent; cairnd --lockstep counts every pulse, places every point
// and assembles the sweeps; `cairn map` (map_recording_3d) reads the same bytes once with the index
// pulses and once as constant_speed (config/profiles/sim.yaml): with the pulses the relative pose
// error is far smaller and within the bounds of a constant-speed actuator.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/recording_mapper_3d.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/relative_pose_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"
#include "process_runner.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;
using cairn::testing::fresh_temp_dir;
using cairn::testing::read_file;
using cairn::testing::run_to_completion;

const fs::path kSource = CAIRN_SOURCE_DIR;
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kIndexProfile = kSource / "config/profiles/sim-index.yaml";
const fs::path kConstantSpeedProfile = kSource / "config/profiles/sim.yaml";
constexpr double kDurationS = 6.0;
// A slow drift of the actuator speed (motor load, supply voltage): ±2 % of 0.5 turn/s over 12 s, so a
// constant_speed angle is up to 2·rate·A·P = 0.24 rad off at 6 s; between index pulses the linear
// interpolation stays within ~0.02 rad.
constexpr double kSpeedVariation = 0.02;
constexpr double kSpeedVariationPeriodS = 12.0;

class IndexPulseMapping : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fresh_temp_dir("index_pulse_mapping"));
    recording_ = *dir_ / "ramps-index.mcap";
    ground_truth_ = *dir_ / "ramps-index.tum";
    sim::Scenario scenario = sim::load_scenario(kSource / "tools/sim/scenarios/ramps.yaml");
    scenario.vlp16.actuator_speed_variation = kSpeedVariation;
    scenario.vlp16.actuator_speed_variation_period_s = kSpeedVariationPeriodS;
    sim::SimulationOptions options;
    options.seed = 1;
    options.duration_s = kDurationS;
    options.profile = kIndexProfile;
    sim::Simulation simulation(scenario, options);
    simulation.record(recording_);
    simulation.trajectory().write_tum(ground_truth_, 200.0, simulation.start_time().to_seconds());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  struct Errors {
    double ate_rmse_m = 0.0;
    double rpe_median_m = 0.0;
    double rpe_p95_m = 0.0;
    double rpe_median_deg = 0.0;
  };
  static Errors map_and_evaluate(const fs::path& profile_path, daemon::RecordingMapper3dResult* out = nullptr) {
    const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
    const daemon::RecordingMapper3dOptions options = daemon::default_recording_mapper_3d_options(profile);
    const Result<daemon::RecordingMapper3dResult> r = daemon::map_recording_3d(recording_, profile, options);
    EXPECT_TRUE(r.ok()) << r.error().message;
    if (!r.ok()) return {};
    if (out) *out = *r;
    const Result<mapping::Trajectory3d> reference = mapping::read_tum_trajectory_file(ground_truth_.string());
    EXPECT_TRUE(reference.ok()) << reference.error().message;
    if (!reference.ok()) return {};
    Errors errors;
    mapping::AbsoluteTrajectoryErrorOptions ate;
    ate.association.mode = mapping::TrajectoryAssociation::kByStamp;
    ate.alignment = mapping::AlignmentKind::kSe3;
    const auto a = mapping::absolute_trajectory_error(r->imu_rate_poses, *reference, ate);
    EXPECT_TRUE(a.ok()) << a.error().message;
    mapping::RelativePoseErrorOptions rpe;
    rpe.association.mode = mapping::TrajectoryAssociation::kByStamp;
    rpe.window_s = 0.5;
    const auto e = mapping::relative_pose_error(r->imu_rate_poses, *reference, rpe);
    EXPECT_TRUE(e.ok()) << e.error().message;
    if (!a.ok() || !e.ok()) return {};
    EXPECT_GE(e->pairs, 200U);
    errors.ate_rmse_m = a->translation_m.rmse;
    errors.rpe_median_m = e->translation_m.median;
    errors.rpe_p95_m = e->translation_m.p95;
    errors.rpe_median_deg = e->rotation_deg.median;
    std::printf("%s: %zu sweeps (%zu registered), %llu index pulses; ATE RMSE %.4f m; RPE 0.5 s median %.4f p95 "
                "%.4f m, median %.3f deg\n",
                profile_path.filename().c_str(), r->sweeps, r->registered_sweeps,
                static_cast<unsigned long long>(r->index_pulses), errors.ate_rmse_m, errors.rpe_median_m,
                errors.rpe_p95_m, errors.rpe_median_deg);
    return errors;
  }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path recording_, ground_truth_;
};

TEST_F(IndexPulseMapping, CairndCountsEveryPulseAndPlacesEveryPoint) {
  const fs::path out = *dir_ / "cairnd";
  fs::create_directories(out);
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", kIndexProfile.string(), "--replay", recording_.string(),
                               "--lockstep", "--output-dir", out.string()},
                              out / "cairnd"),
            0)
      << read_file(out / "cairnd.stderr");
  const nlohmann::json s = nlohmann::json::parse(read_file(out / "summary.json"));
  // 6 s at 0.5 turn/s, up to 2 % faster, from θ = 0 at t = 0: θ(6 s) = 6π + 0.24 rad, pulses at turns 0..3.
  const auto& gpio = s["gpio"]["decode.actuator_index"];
  EXPECT_EQ(gpio["decode_errors"].get<int>(), 0);
  EXPECT_EQ(gpio["feed_overflows"].get<int>(), 0);
  EXPECT_EQ(gpio["pulses"].get<int>(), 4);
  EXPECT_EQ(gpio["pulses"].get<int>(), gpio["records"].get<int>());
  const auto& actuated = s["lidar"]["decode.vlp16"]["actuated"];
  EXPECT_EQ(actuated["index_pulses_accepted"].get<int>(), gpio["pulses"].get<int>());
  EXPECT_EQ(actuated["index_pulses_rejected"].get<int>(), 0);
  EXPECT_EQ(actuated["encoder_samples"].get<int>(), 0);
  // The first pulse is at the start, so no point waits for an angle it never gets.
  EXPECT_EQ(actuated["points_without_angle"].get<int>(), 0);
  // Half-turn sweeps: 6 s ≈ 3 turns ≈ 6 sweeps (the last one may be partial and discarded).
  EXPECT_GE(s["lidar"]["decode.vlp16"]["sweeps"].get<int>(), 5);
  EXPECT_EQ(s["lidar"]["decode.vlp16"]["sweeps_dropped"].get<int>(), 0);
  EXPECT_GE(s["odometry"]["lidar"]["sweeps_registered"].get<int>(), 4);
  EXPECT_EQ(s["odometry"]["lidar"]["sweeps_rejected"].get<int>(), 0);
}

TEST_F(IndexPulseMapping, OfflineMappingWithIndexPulsesHasASmallerRelativePoseErrorThanAConstantSpeedReading) {
  daemon::RecordingMapper3dResult indexed;
  const Errors with_pulses = map_and_evaluate(kIndexProfile, &indexed);
  const Errors constant_speed = map_and_evaluate(kConstantSpeedProfile);
  EXPECT_EQ(indexed.index_pulses, 4U);
  EXPECT_EQ(indexed.index_pulses_rejected, 0U);
  EXPECT_EQ(indexed.decode_errors, 0U);
  EXPECT_GE(indexed.registered_sweeps, 4U);
  ASSERT_GT(with_pulses.rpe_median_m, 0.0);
  // Measured (seed 1, 6 s): RPE 0.5 s median 0.010 m / 0.31 deg with the pulses, 0.024 m / 1.40 deg as
  // constant_speed; ATE RMSE 0.036 vs 0.032 m, both at the pipeline's floor over 6 s (10 s: 0.028 vs
  // 0.033 m), so the ATE is only bounded. Ignoring the pulses would give the constant_speed figures.
  EXPECT_LT(with_pulses.rpe_median_deg, 0.5 * constant_speed.rpe_median_deg);
  EXPECT_LT(with_pulses.rpe_median_m, 0.7 * constant_speed.rpe_median_m);
  // The bounds of map_3d_ramps_test (constant actuator speed) hold with the pulses despite the drift.
  EXPECT_LT(with_pulses.rpe_median_m, 0.03);
  EXPECT_LT(with_pulses.rpe_median_deg, 1.0);
  EXPECT_LT(with_pulses.rpe_p95_m, 0.15);
  EXPECT_LT(with_pulses.ate_rmse_m, 0.1);  // cairnd_odometry_test's bound
}

}  // namespace
}  // namespace cairn
