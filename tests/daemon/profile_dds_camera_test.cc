// The robot profile's dds keys for camera topics: defaults, explicit values, range and unknown-key errors.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cairn/core/config_error.h"
#include "cairn/daemon/profile.h"

namespace cairn::daemon {
namespace {

const std::string kCameraSource =
    "description: \"dds camera keys\"\n"
    "sources:\n"
    "  - name: cam0\n"
    "    device: v4l2_camera\n"
    "    v4l2: {device_path: /dev/video0, width: 64, height: 48, pixel_format: MJPG}\n"
    "    critical: false\n";

std::filesystem::path write_profile(const std::string& text) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "cairn_profile_dds_camera_test" /
                                    testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "cameras.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(ProfileDdsCameras, DefaultsPublishEveryCameraAtFiveHz) {
  const RobotProfile p = load_robot_profile(write_profile(kCameraSource + "dds:\n  enabled: true\n"));
  EXPECT_TRUE(p.dds.cameras);
  EXPECT_DOUBLE_EQ(p.dds.camera_max_rate_hz, 5.0);
}

TEST(ProfileDdsCameras, ReadsExplicitValues) {
  const RobotProfile p = load_robot_profile(
      write_profile(kCameraSource + "dds:\n  enabled: true\n  cameras: false\n  camera_max_rate_hz: 0\n"));
  EXPECT_FALSE(p.dds.cameras);
  EXPECT_DOUBLE_EQ(p.dds.camera_max_rate_hz, 0.0);
}

TEST(ProfileDdsCameras, RejectsOutOfRangeRateAndUnknownKeys) {
  try {
    load_robot_profile(write_profile(kCameraSource + "dds:\n  camera_max_rate_hz: -1\n"));
    ADD_FAILURE() << "negative rate accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_max_rate_hz"), std::string::npos) << e.what();
  }
  try {
    load_robot_profile(write_profile(kCameraSource + "dds:\n  camera_rate_hz: 2\n"));
    ADD_FAILURE() << "unknown key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_rate_hz"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cairn::daemon
