// The profile's odometry.submap_insertions key: its default, its range, and the LIO submap size
// cairnd and `cairn map` build from it (sweep_odometry_options).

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
  return cairn::testing::write_test_profile("cairn_profile_odometry_submaps", name, cairn::testing::imu_only_profile(odometry));
}

std::string error_of(const fs::path& path) { return cairn::testing::profile_load_error(path); }

TEST(ProfileOdometrySubmaps, DefaultIsFortyInsertions) {
  const RobotProfile p = load_robot_profile(write_profile("default", ""));
  EXPECT_EQ(p.odometry.submap_insertions, 40);
  EXPECT_EQ(sweep_odometry_options(p, p.sources.front()).lio.submaps.insertions_per_submap, 40U);
}

TEST(ProfileOdometrySubmaps, KeyBecomesTheLioSubmapSize) {
  const RobotProfile p = load_robot_profile(write_profile("keys", "odometry:\n  submap_insertions: 8\n"));
  EXPECT_EQ(p.odometry.submap_insertions, 8);
  EXPECT_EQ(sweep_odometry_options(p, p.sources.front()).lio.submaps.insertions_per_submap, 8U);
}

TEST(ProfileOdometrySubmaps, OutOfRangeValuesNameTheKey) {
  for (const char* value : {"1", "100001", "-3"}) {
    const std::string e =
        error_of(write_profile("range", std::string("odometry:\n  submap_insertions: ") + value + "\n"));
    EXPECT_NE(e.find("submap_insertions"), std::string::npos) << value << ": " << e;
  }
  EXPECT_EQ(error_of(write_profile("edges", "odometry:\n  submap_insertions: 2\n")), "");
  EXPECT_EQ(error_of(write_profile("edges_high", "odometry:\n  submap_insertions: 100000\n")), "");
}

}  // namespace
}  // namespace cairn::daemon
