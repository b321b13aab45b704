// The robot profile's dds keys for iceoryx shared memory: defaults, explicit values, and wrong-type,
// out-of-range and empty-command errors naming the key.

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

TEST(ProfileDdsSharedMemory, DefaultsLeaveSharedMemoryOff) {
  const RobotProfile p = load_robot_profile(write_test_profile("cairn_profile_dds_shm", "defaults", dds_profile("")));
  EXPECT_FALSE(p.dds.shared_memory);
  EXPECT_EQ(p.dds.roudi_command, "iox-roudi");
  EXPECT_DOUBLE_EQ(p.dds.roudi_start_timeout_s, 5.0);
}

TEST(ProfileDdsSharedMemory, ReadsExplicitValues) {
  const RobotProfile p = load_robot_profile(write_test_profile(
      "cairn_profile_dds_shm", "explicit",
      dds_profile("  shared_memory: true\n  roudi_command: \"/usr/bin/iox-roudi -l warning\"\n"
                  "  roudi_start_timeout_s: 2.5\n")));
  EXPECT_TRUE(p.dds.shared_memory);
  EXPECT_EQ(p.dds.roudi_command, "/usr/bin/iox-roudi -l warning");
  EXPECT_DOUBLE_EQ(p.dds.roudi_start_timeout_s, 2.5);
}

TEST(ProfileDdsSharedMemory, RejectsWrongTypeOutOfRangeAndEmptyCommand) {
  // Line 8 is "dds:", 9 "  enabled: true", so the key under test is on line 10.
  const std::string wrong_type = profile_load_error(
      write_test_profile("cairn_profile_dds_shm", "wrong_type", dds_profile("  shared_memory: maybe\n")));
  EXPECT_NE(wrong_type.find("shared_memory"), std::string::npos) << wrong_type;
  EXPECT_NE(wrong_type.find(":10:"), std::string::npos) << wrong_type;

  const std::string too_long = profile_load_error(
      write_test_profile("cairn_profile_dds_shm", "too_long", dds_profile("  roudi_start_timeout_s: 500\n")));
  EXPECT_NE(too_long.find("roudi_start_timeout_s"), std::string::npos) << too_long;
  const std::string zero = profile_load_error(
      write_test_profile("cairn_profile_dds_shm", "zero", dds_profile("  roudi_start_timeout_s: 0\n")));
  EXPECT_NE(zero.find("roudi_start_timeout_s"), std::string::npos) << zero;

  const std::string empty = profile_load_error(
      write_test_profile("cairn_profile_dds_shm", "empty", dds_profile("  roudi_command: \"  \"\n")));
  EXPECT_NE(empty.find("roudi_command"), std::string::npos) << empty;
  EXPECT_NE(empty.find("empty command"), std::string::npos) << empty;

  const std::string unknown = profile_load_error(
      write_test_profile("cairn_profile_dds_shm", "unknown", dds_profile("  roudi_timeout_s: 1\n")));
  EXPECT_NE(unknown.find("roudi_timeout_s"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace cairn::daemon
