#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cairn/drivers/ouster/ouster_metadata.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;
const fs::path kSdk = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";
const fs::path kRust = fs::path(CAIRN_SHARED_DATA_DIR) / "lidar-pcaps-rust-lidar-utils";

#define REQUIRE_FILE(p) \
  if (!fs::exists(p)) GTEST_SKIP() << "missing " << (p)

TEST(OusterMetadata, ReadsLegacyFlatLayoutWithDataFormatObject) {
  const fs::path p = kSdk / "OS-1-128_v2.3.0_1024x10.json";
  REQUIRE_FILE(p);
  const OusterMetadata md = load_ouster_metadata(p);
  EXPECT_FALSE(md.nested_layout);
  EXPECT_EQ(md.prod_line, "OS-1-128");
  EXPECT_EQ(md.build_rev, "v2.3.0");
  EXPECT_EQ(md.prod_sn, "122201000998");
  EXPECT_EQ(md.initialization_id, 7109750U);
  EXPECT_EQ(md.lidar_mode, "1024x10");
  EXPECT_EQ(md.mode_fps, 10);
  EXPECT_EQ(md.columns_per_frame, 1024);
  EXPECT_EQ(md.columns_per_packet, 16);
  EXPECT_EQ(md.pixels_per_column, 128);
  EXPECT_EQ(md.udp_profile_lidar, OusterLidarProfile::kRng15Rfl8Nir8);
  EXPECT_EQ(md.udp_profile_imu, OusterImuProfile::kLegacy);
  EXPECT_EQ(md.udp_port_lidar, 7502);
  ASSERT_EQ(md.beam_altitude_angles_deg.size(), 128U);
  EXPECT_DOUBLE_EQ(md.beam_altitude_angles_deg[0], 20.95);
  EXPECT_DOUBLE_EQ(md.beam_azimuth_angles_deg[1], 1.41);
  ASSERT_EQ(md.pixel_shift_by_row.size(), 128U);
  EXPECT_EQ(md.pixel_shift_by_row[0], 24);
  EXPECT_EQ(md.pixel_shift_by_row[3], 0);
  EXPECT_EQ((md.column_window), (std::array<int, 2>{0, 1023}));
  EXPECT_DOUBLE_EQ(md.lidar_origin_to_beam_origin_mm, 15.806);
  EXPECT_DOUBLE_EQ(md.beam_to_lidar_transform[3], 15.806);  // derived when the file has none
  EXPECT_DOUBLE_EQ(md.lidar_to_sensor_transform[0], -1.0);
  EXPECT_DOUBLE_EQ(md.lidar_to_sensor_transform[11], 36.18);
}

TEST(OusterMetadata, ReadsNestedSensorInfoLayout) {
  const fs::path p = kSdk / "OS-1-128_767798045_1024x10_20230712_120049.json";
  REQUIRE_FILE(p);
  const OusterMetadata md = load_ouster_metadata(p);
  EXPECT_TRUE(md.nested_layout);
  EXPECT_EQ(md.prod_line, "OS-1-128");
  EXPECT_EQ(md.build_rev, "767798045");
  EXPECT_EQ(md.initialization_id, 390076U);
  EXPECT_EQ(md.udp_profile_lidar, OusterLidarProfile::kFusaRng15Rfl8Nir8Dual);
  EXPECT_EQ(md.timestamp_mode, "TIME_FROM_INTERNAL_OSC");
  EXPECT_EQ(md.pixels_per_column, 128);
  EXPECT_EQ(md.columns_per_frame, 1024);
  EXPECT_DOUBLE_EQ(md.lidar_origin_to_beam_origin_mm, 16.721);
  EXPECT_EQ(md.beam_altitude_angles_deg.size(), 128U);
}

TEST(OusterMetadata, ReadsZoneMonitorFirmwareWithImuProfileAndUnknownLidarProfile) {
  const fs::path p = kSdk / "imu_zm_no_lidar_0.json";
  REQUIRE_FILE(p);
  const OusterMetadata md = load_ouster_metadata(p);
  EXPECT_EQ(md.udp_profile_imu, OusterImuProfile::kAccel32Gyro32Nmea);
  EXPECT_EQ(md.udp_profile_lidar, OusterLidarProfile::kUnknown);
  EXPECT_EQ(md.udp_profile_lidar_name, "RNG19_RFL8_SIG16_NIR16_ZONE16");
  EXPECT_EQ(md.udp_port_imu, 7513);
  EXPECT_EQ(md.columns_per_frame, 2048);
}

TEST(OusterMetadata, ReducedLegacyFileGetsDefaultsFromModeAndAngles) {
  for (const fs::path& p : {kSdk / "OS-1-64_sensor_config_reduced.json", kRust / "ouster_example.json"}) {
    REQUIRE_FILE(p);
    SCOPED_TRACE(p.string());
    const OusterMetadata md = load_ouster_metadata(p);
    EXPECT_EQ(md.pixels_per_column, 64);
    EXPECT_EQ(md.columns_per_frame, 1024);
    EXPECT_EQ(md.udp_profile_lidar, OusterLidarProfile::kLegacy);
    EXPECT_DOUBLE_EQ(md.lidar_origin_to_beam_origin_mm, 12.163);
    ASSERT_EQ(md.pixel_shift_by_row.size(), 64U);
    // Staggering implied by the beam azimuths: round(az · W / 360).
    EXPECT_EQ(md.pixel_shift_by_row[0], static_cast<int>(std::lround(md.beam_azimuth_angles_deg[0] * 1024 / 360.0)));
  }
}

TEST(OusterMetadata, ErrorsNameTheKeyPath) {
  auto bad_angle = parse_ouster_metadata(
      R"({"beam_intrinsics": {"beam_altitude_angles": [1, "x"], "beam_azimuth_angles": [0, 0]},
          "lidar_data_format": {"columns_per_frame": 512, "pixels_per_column": 2}})");
  ASSERT_FALSE(bad_angle.ok());
  EXPECT_NE(bad_angle.error().message.find("beam_intrinsics.beam_altitude_angles[1]"), std::string::npos)
      << bad_angle.error().message;

  auto wrong_count = parse_ouster_metadata(
      R"({"beam_altitude_angles": [1, 2, 3], "beam_azimuth_angles": [0, 0, 0],
          "data_format": {"columns_per_frame": 512, "pixels_per_column": 3, "pixel_shift_by_row": [1, 2]}})");
  ASSERT_FALSE(wrong_count.ok());
  EXPECT_NE(wrong_count.error().message.find("data_format.pixel_shift_by_row"), std::string::npos)
      << wrong_count.error().message;

  auto bad_transform = parse_ouster_metadata(
      R"({"beam_altitude_angles": [1], "beam_azimuth_angles": [0], "lidar_mode": "512x10",
          "lidar_to_sensor_transform": [1, 0, 0]})");
  ASSERT_FALSE(bad_transform.ok());
  EXPECT_NE(bad_transform.error().message.find("lidar_to_sensor_transform"), std::string::npos);

  auto bad_mode = parse_ouster_metadata(R"({"beam_altitude_angles": [1], "beam_azimuth_angles": [0], "lidar_mode": "fast"})");
  ASSERT_FALSE(bad_mode.ok());
  EXPECT_NE(bad_mode.error().message.find("lidar_mode"), std::string::npos);

  auto missing = parse_ouster_metadata(R"({"sensor_info": {}, "beam_intrinsics": {}})");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("beam_intrinsics.beam_altitude_angles: missing"), std::string::npos)
      << missing.error().message;

  EXPECT_FALSE(parse_ouster_metadata("{not json").ok());
  EXPECT_FALSE(parse_ouster_metadata("[]").ok());
}

TEST(OusterMetadata, RejectsFrameWidthNotAMultipleOfColumnsPerPacket) {
  auto r = parse_ouster_metadata(
      R"({"beam_altitude_angles": [1], "beam_azimuth_angles": [0],
          "data_format": {"columns_per_frame": 1000, "columns_per_packet": 16, "pixels_per_column": 1}})");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("columns_per_frame"), std::string::npos);
}

TEST(OusterMetadata, LoadThrowsWithThePathForAMissingFile) {
  try {
    (void)load_ouster_metadata("/nonexistent/meta.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/meta.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace cairn::drivers
