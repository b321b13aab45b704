// The profile's odometry ablation keys (issue 6 item 5): tsdf_levels (multi- vs single resolution),
// tsdf_update (projective vs Euclidean) and matching (TSDF vs probability grids), their defaults, errors, and what cairnd and `cairn map` build
// from them (sweep_odometry_options).

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/sweep_odometry.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& sections) {
  return cairn::testing::write_test_profile("cairn_profile_odometry_ablation", name,
                                            cairn::testing::imu_only_profile(sections));
}

std::string error_of(const fs::path& path) { return cairn::testing::profile_load_error(path); }

TEST(ProfileOdometryAblation, DefaultsAreTwoLevelsAndTheProjectiveUpdate) {
  const RobotProfile p = load_robot_profile(write_profile("default", ""));
  const SweepOdometryOptions o = sweep_odometry_options(p, p.sources.front());
  EXPECT_EQ(o.lio.submaps.map.levels, 2);
  EXPECT_EQ(o.lio.submaps.inserter.update_rule, mapping::TsdfUpdateRule::kProjective);
  EXPECT_FALSE(o.lio.probability_matching);
}

TEST(ProfileOdometryAblation, KeysBecomeTheSubmapLevelsAndUpdateRule) {
  const RobotProfile p =
      load_robot_profile(write_profile("keys", "odometry:\n  tsdf_levels: 1\n  tsdf_update: euclidean\n  matching: probability\n"));
  const SweepOdometryOptions o = sweep_odometry_options(p, p.sources.front());
  EXPECT_TRUE(o.lio.probability_matching);
  EXPECT_EQ(o.lio.submaps.map.levels, 1);
  EXPECT_EQ(o.lio.submaps.inserter.update_rule, mapping::TsdfUpdateRule::kApproximateEuclidean);
}

TEST(ProfileOdometryAblation, SubsamplingKeysBecomeTheLidarOdometrysOptions) {
  const RobotProfile p = load_robot_profile(write_profile(
      "subsampling", "odometry:\n  registration_voxel_m: 0.3\n  max_registration_points: 1500\n"
                     "  insertion_voxel_m: 0.15\n  max_iterations: 6\n"));
  const SweepOdometryOptions o = sweep_odometry_options(p, p.sources.front());
  EXPECT_DOUBLE_EQ(o.lio.registration_voxel_m, 0.3);
  EXPECT_EQ(o.lio.max_registration_points, 1500U);
  EXPECT_DOUBLE_EQ(o.lio.insertion_voxel_m, 0.15);
  EXPECT_EQ(o.lio.max_iterations, 6);
  const SweepOdometryOptions d = sweep_odometry_options(load_robot_profile(write_profile("defaults", "")), p.sources.front());
  const estimation::LidarInertialOdometryOptions built_in;
  EXPECT_DOUBLE_EQ(d.lio.registration_voxel_m, built_in.registration_voxel_m);
  EXPECT_EQ(d.lio.max_registration_points, built_in.max_registration_points);
  EXPECT_DOUBLE_EQ(d.lio.insertion_voxel_m, built_in.insertion_voxel_m);
  EXPECT_EQ(d.lio.max_iterations, built_in.max_iterations);
  EXPECT_NE(error_of(write_profile("few", "odometry:\n  max_registration_points: 10\n")).find("max_registration_points"),
            std::string::npos);
}

TEST(ProfileOdometryAblation, BadValuesNameTheKey) {
  for (const char* value : {"0", "5"}) {
    const std::string e = error_of(write_profile("levels", std::string("odometry:\n  tsdf_levels: ") + value + "\n"));
    EXPECT_NE(e.find("tsdf_levels"), std::string::npos) << value << ": " << e;
  }
  const std::string e = error_of(write_profile("update", "odometry:\n  tsdf_update: signed\n"));
  EXPECT_NE(e.find("tsdf_update"), std::string::npos) << e;
  EXPECT_NE(e.find("projective or euclidean"), std::string::npos) << e;
  const std::string m = error_of(write_profile("matching", "odometry:\n  matching: occupancy\n"));
  EXPECT_NE(m.find("matching"), std::string::npos) << m;
  EXPECT_NE(m.find("tsdf or probability"), std::string::npos) << m;
}

TEST(ProfileOdometryAblation, LoopClosureNeedsItsSearchLevelInTheSubmaps) {
  // The loop-closure search runs on level 1 by default: a single-resolution odometry has none.
  const std::string e =
      error_of(write_profile("search", "odometry:\n  tsdf_levels: 1\nloop_closure:\n  enabled: true\n"));
  EXPECT_NE(e.find("search_level"), std::string::npos) << e;
  EXPECT_EQ(error_of(write_profile("search0", "odometry:\n  tsdf_levels: 1\nloop_closure:\n  enabled: true\n"
                                              "  search_level: 0\n")),
            "");
}

}  // namespace
}  // namespace cairn::daemon
