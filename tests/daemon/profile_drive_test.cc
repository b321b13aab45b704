// Profile section drive: cairnd's motor command path. The default command is RPDO1 0x60FF of the
// encoder nodes in their velocity units; errors name the key and line.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& tracks_extra, const std::string& drive) {
  return cairn::testing::write_test_profile("cairn_profile_drive", name,
                                            "description: \"test\"\nsources:\n"
                                            "  - name: tracks\n"
                                            "    device: canopen_track_encoders\n"
                                            "    can: {candump_stream: /run/cairn/tracks}\n"
                                            "    expected_rate_hz: 320\n" +
                                                tracks_extra +
                                                "  - name: imu\n"
                                                "    device: xsens_mti\n"
                                                "    serial: {device_path: /dev/ttyUSB0, baud_rate: 921600}\n"
                                                "    expected_rate_hz: 100\n"
                                                "realtime: {enabled: false}\n" +
                                                drive);
}

TEST(ProfileDrive, AbsentMeansNoMotorCommands) {
  const RobotProfile p = load_robot_profile(write_profile("absent", "", ""));
  EXPECT_FALSE(p.drive.enabled);
  EXPECT_TRUE(p.dds.velocity_commands);
}

TEST(ProfileDrive, DefaultsToRpdo1OfTheEncoderNodesInTheirUnits) {
  const RobotProfile p = load_robot_profile(write_profile(
      "default",
      "    track_encoders: {preset: canopen_tpdo, canopen_tpdo: {left_node_id: 3, right_node_id: 4, gear_ratio: 30, "
      "velocity_unit: counts_per_s, counts_per_motor_rev: 4096, sprocket_radius_m: 0.1, right_inverted: true}}\n",
      "drive: {source: tracks, track_width_m: 0.62, max_track_speed_m_s: 0.8, deadman_timeout_s: 0.4}\n"));
  ASSERT_TRUE(p.drive.enabled);
  EXPECT_EQ(p.drive.source, "tracks");
  EXPECT_EQ(p.drive.command.left.can_id, 0x203U);
  EXPECT_EQ(p.drive.command.right.can_id, 0x204U);
  EXPECT_EQ(p.drive.command.left.offset_bytes, 0);
  EXPECT_EQ(p.drive.command.left.length_bytes, 4);
  const drivers::TrackEncoderConfig& encoders = *p.sources[0].track_encoders;
  EXPECT_DOUBLE_EQ(p.drive.command.left.scale, encoders.left.velocity.scale);
  EXPECT_DOUBLE_EQ(p.drive.command.right.scale, encoders.right.velocity.scale);
  EXPECT_LT(p.drive.command.right.scale, 0.0) << "the inverted drive keeps its sign";
  EXPECT_DOUBLE_EQ(p.drive.limits.kinematics.track_width_m, 0.62);
  EXPECT_DOUBLE_EQ(p.drive.limits.max_track_speed_m_s, 0.8);
  EXPECT_DOUBLE_EQ(p.drive.limits.deadman_timeout.to_seconds(), 0.4);
  EXPECT_DOUBLE_EQ(p.drive.period_s, 0.02);
}

TEST(ProfileDrive, ACustomCommandLayoutIsRead) {
  const RobotProfile p = load_robot_profile(write_profile(
      "custom", "",
      "drive:\n  source: tracks\n  track_width_m: 0.5\n"
      "  command: {preset: custom, left: {id: 0x321, offset_bytes: 0, length_bytes: 2, scale: 0.001},\n"
      "            right: {id: 0x321, offset_bytes: 2, length_bytes: 2, scale: 0.001}}\n"));
  EXPECT_EQ(p.drive.command.left.can_id, 0x321U);
  EXPECT_EQ(p.drive.command.right.offset_bytes, 2);
}

TEST(ProfileDrive, ASourceThatIsNoTrackBusIsRefused) {
  const std::string error = cairn::testing::profile_load_error(
      write_profile("not_tracks", "", "drive: {source: imu, track_width_m: 0.5}\n"));
  EXPECT_NE(error.find("drive source 'imu' is not a canopen_track_encoders source"), std::string::npos) << error;
  EXPECT_NE(error.find(":12:"), std::string::npos) << "line of the drive map: " << error;
}

TEST(ProfileDrive, UnknownKeysMissingWidthAndAPeriodTooLongForTheDeadmanAreRefused) {
  EXPECT_NE(cairn::testing::profile_load_error(
                write_profile("unknown", "", "drive: {source: tracks, track_width_m: 0.5, max_speed: 1}\n"))
                .find("max_speed"),
            std::string::npos);
  EXPECT_NE(cairn::testing::profile_load_error(write_profile("width", "", "drive: {source: tracks}\n"))
                .find("track_width_m"),
            std::string::npos);
  const std::string period = cairn::testing::profile_load_error(write_profile(
      "period", "", "drive: {source: tracks, track_width_m: 0.5, period_s: 0.2, deadman_timeout_s: 0.3}\n"));
  EXPECT_NE(period.find("at most half the dead-man timeout"), std::string::npos) << period;
}

}  // namespace
}  // namespace cairn::daemon
