// The profile's odometry.gravity_weight key: off by default, its range, and the LIO option cairnd and
// `cairn map` build from it (sweep_odometry_options).

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/sweep_odometry.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& odometry) {
  return cairn::testing::write_test_profile("cairn_profile_odometry_gravity", name, cairn::testing::imu_only_profile(odometry));
}

TEST(ProfileOdometryGravity, OffByDefault) {
  const RobotProfile p = load_robot_profile(write_profile("default", ""));
  EXPECT_EQ(p.odometry.gravity_weight, 0.0);
  EXPECT_EQ(sweep_odometry_options(p, p.sources.front()).lio.gravity_weight, 0.0);
}

TEST(ProfileOdometryGravity, KeyBecomesTheLioWeight) {
  const RobotProfile p = load_robot_profile(write_profile("keys", "odometry:\n  gravity_weight: 200\n"));
  EXPECT_EQ(p.odometry.gravity_weight, 200.0);
  EXPECT_EQ(sweep_odometry_options(p, p.sources.front()).lio.gravity_weight, 200.0);
}

TEST(ProfileOdometryGravity, NegativeOrNonNumericValuesNameTheKey) {
  for (const char* value : {"-1", "1e7", "strong"}) {
    const std::string e = cairn::testing::profile_load_error(
        write_profile("bad", std::string("odometry:\n  gravity_weight: ") + value + "\n"));
    EXPECT_NE(e.find("gravity_weight"), std::string::npos) << value << ": " << e;
  }
}

}  // namespace
}  // namespace cairn::daemon
