// The robot profile's dds.handover_spin_us: off by default, an explicit value, and out-of-range and
// wrong-type errors naming the key and its line.

#include <gtest/gtest.h>

#include <string>

#include "cairn/daemon/profile.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

using cairn::testing::imu_only_profile;
using cairn::testing::profile_load_error;
using cairn::testing::write_test_profile;

std::string dds_profile(const std::string& keys) { return imu_only_profile("dds:\n  enabled: true\n" + keys); }

TEST(ProfileDdsHandoverSpin, OffByDefault) {
  const RobotProfile p = load_robot_profile(write_test_profile("cairn_profile_dds_spin", "defaults", dds_profile("")));
  EXPECT_DOUBLE_EQ(p.dds.handover_spin_us, 0.0);
}

TEST(ProfileDdsHandoverSpin, ReadsAnExplicitValue) {
  const RobotProfile p = load_robot_profile(
      write_test_profile("cairn_profile_dds_spin", "explicit", dds_profile("  handover_spin_us: 150\n")));
  EXPECT_DOUBLE_EQ(p.dds.handover_spin_us, 150.0);
}

TEST(ProfileDdsHandoverSpin, RejectsOutOfRangeAndWrongType) {
  // Line 8 is "dds:", 9 "  enabled: true", so the key under test is on line 10.
  for (const char* value : {"-1", "5000", "fast"}) {
    const std::string error = profile_load_error(write_test_profile(
        "cairn_profile_dds_spin", "bad", dds_profile(std::string("  handover_spin_us: ") + value + "\n")));
    EXPECT_NE(error.find("handover_spin_us"), std::string::npos) << value << ": " << error;
    EXPECT_NE(error.find(":10:"), std::string::npos) << value << ": " << error;
  }
}

}  // namespace
}  // namespace cairn::daemon
