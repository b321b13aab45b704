// Profile keys of the live decoder stages: ouster.metadata_path, xsens.*, track_encoders, and the
// actuator encoder of angle_source: can_encoder.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& sources) {
  return cairn::testing::write_test_profile("cairn_profile_live_keys", name,
                                            "description: \"test\"\nsources:\n" + sources + "realtime: {enabled: false}\n");
}

std::string error_of(const fs::path& path) { return cairn::testing::profile_load_error(path); }

constexpr const char* kTracks = R"(  - name: tracks
    device: canopen_track_encoders
    can: {interface: can0}
    expected_rate_hz: 200
)";

TEST(ProfileLiveKeys, OusterMetadataPathIsTakenFromTheProfileFolder) {
  const fs::path path = write_profile("ouster", R"(  - name: os0
    device: ouster
    udp: {streams: [{name: data, port: 7502}]}
    expected_rate_hz: 640
    ouster: {metadata_path: meta/os0.json}
)");
  const RobotProfile p = load_robot_profile(path);
  ASSERT_TRUE(p.sources[0].ouster.has_value());
  EXPECT_EQ(p.sources[0].ouster->metadata_path, path.parent_path() / "meta/os0.json");
}

TEST(ProfileLiveKeys, XsensOptionsAreReadAndOnlyAllowedOnXsensSources) {
  const RobotProfile p = load_robot_profile(write_profile("xsens", R"(  - name: imu
    device: xsens_mti
    serial: {device_path: /dev/ttyUSB0}
    expected_rate_hz: 400
    xsens: {imu_rate_hz: 400, ack_timeout_s: 0.2, attempts: 5}
)"));
  EXPECT_EQ(p.sources[0].xsens.imu_rate_hz, 400);
  EXPECT_DOUBLE_EQ(p.sources[0].xsens.ack_timeout_s, 0.2);
  EXPECT_EQ(p.sources[0].xsens.attempts, 5);
  const std::string error = error_of(write_profile("xsens_on_radar", R"(  - name: radar
    device: ti_mmwave_radar
    serial: {device_path: /dev/ttyACM1}
    expected_rate_hz: 10
    xsens: {imu_rate_hz: 100}
)"));
  EXPECT_NE(error.find("xsens options on source 'radar'"), std::string::npos) << error;
}

TEST(ProfileLiveKeys, TrackEncoderConfigurationIsReadFromTheSource) {
  const RobotProfile p = load_robot_profile(write_profile("tracks", std::string(kTracks) + R"(    track_encoders:
      preset: canopen_tpdo
      canopen_tpdo: {left_node_id: 3, right_node_id: 4, velocity_unit: counts_per_s, counts_per_motor_rev: 4096, gear_ratio: 30, sprocket_radius_m: 0.1}
)"));
  ASSERT_TRUE(p.sources[0].track_encoders.has_value());
  ASSERT_TRUE(p.sources[0].track_encoders->canopen.has_value());
  EXPECT_EQ(p.sources[0].track_encoders->canopen->left_node_id, 3);
  EXPECT_EQ(p.sources[0].track_encoders->left.velocity.can_id, 0x183U);
}

constexpr const char* kActuatedVlp16 = R"(  - name: vlp16
    device: velodyne_vlp16
    udp: {streams: [{name: data, port: 2368}]}
    expected_rate_hz: 754
    mount: {rotation_rpy_deg: [0, 45, 0]}
    actuated_mount:
      tilt_deg: 45
      angle_source: can_encoder
      index_source: tracks
)";

TEST(ProfileLiveKeys, CanEncoderAngleSourceNeedsItsEncoder) {
  const std::string error = error_of(write_profile("no_encoder", std::string(kActuatedVlp16) + kTracks));
  EXPECT_NE(error.find("has no encoder"), std::string::npos) << error;
  const RobotProfile p = load_robot_profile(write_profile(
      "encoder", std::string(kActuatedVlp16) +
                     "      encoder: {id: 417, offset_bytes: 0, length_bytes: 2, counts_per_turn: 4096}\n" + kTracks));
  ASSERT_TRUE(p.sources[0].actuated_mount->encoder.has_value());
  EXPECT_EQ(p.sources[0].actuated_mount->encoder->signal.can_id, 417U);
  EXPECT_EQ(p.sources[0].actuated_mount->encoder->signal.length_bytes, 2);
  EXPECT_DOUBLE_EQ(p.sources[0].actuated_mount->encoder->counts_per_turn, 4096.0);
}

}  // namespace
}  // namespace cairn::daemon
