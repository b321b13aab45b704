// Range → XYZ (protocols.md §2.5), destaggering (§2.6) and IMU packets (§2.7).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>
#include <vector>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_imu_packet.h"
#include "cairn/drivers/ouster/ouster_lidar_scan.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_xyz.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;
const fs::path kSdk = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";

OusterMetadata worked_example_metadata() {
  // The OS-1-128 example of protocols.md §2.4/2.5 (row 0 only matters).
  auto md = parse_ouster_metadata(R"({
    "beam_altitude_angles": [21.34, 21.03], "beam_azimuth_angles": [4.27, 1.43],
    "lidar_origin_to_beam_origin_mm": 15.806, "lidar_mode": "1024x10",
    "lidar_to_sensor_transform": [-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1]})");
  EXPECT_TRUE(md.ok()) << (md.ok() ? "" : md.error().message);
  return *md;
}

TEST(OusterXyz, ReproducesTheWorkedExample) {
  const OusterXyzLut lut(worked_example_metadata());
  const auto exact = lut.point_exact(0, 256, 5000.0);
  EXPECT_NEAR(exact[0], 0.3457, 1e-4);
  EXPECT_NEAR(exact[1], 4.6454, 1e-4);
  EXPECT_NEAR(exact[2], 1.8499, 1e-4);
  const auto fast = lut.point(0, 256, 5000);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(fast[k], exact[k], 2e-6);
}

TEST(OusterXyz, LookupTableMatchesTheDirectFormulaOnEveryPixelOfARealSensor) {
  const fs::path json = kSdk / "OS-0-32-U1_v2.2.0_1024x10.json";
  if (!fs::exists(json)) GTEST_SKIP() << "missing " << json;
  const OusterMetadata md = load_ouster_metadata(json);
  const OusterXyzLut lut(md);
  double worst = 0;
  for (int row = 0; row < md.pixels_per_column; ++row) {
    for (int m = 0; m < md.columns_per_frame; m += 7) {
      for (const std::uint32_t r : {300U, 5000U, 120000U}) {
        const auto e = lut.point_exact(row, m, r);
        const auto f = lut.point(row, m, r);
        for (std::size_t k = 0; k < 3; ++k) worst = std::max(worst, std::abs(e[k] - static_cast<double>(f[k])));
        // The beam origin is n mm off the axis: |p| differs from r by at most n + |t|.
        const double norm = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        ASSERT_NEAR(norm, r * 1e-3, (md.lidar_origin_to_beam_origin_mm + 40.0) * 1e-3);
      }
    }
  }
  EXPECT_LT(worst, 2e-5);  // float rounding at 120 m
}

TEST(OusterXyz, ProjectLeavesZeroRangeAtOrigin) {
  const OusterMetadata md = worked_example_metadata();
  const OusterXyzLut lut(md);
  std::vector<std::uint32_t> range(2 * 1024, 0);
  range[256] = 5000;
  std::vector<float> xyz(3 * range.size(), 9.0F);
  lut.project(range, xyz);
  EXPECT_NEAR(xyz[3 * 256 + 1], 4.6454, 1e-4);
  EXPECT_EQ(xyz[0], 0.0F);
  EXPECT_EQ(xyz[3 * 1024 + 2], 0.0F);
}

TEST(OusterDestagger, ShiftsEachRowByItsPixelShift) {
  // H = 2, W = 4: row 0 shift 1, row 1 shift −1.
  const std::vector<std::uint16_t> staggered = {0, 1, 2, 3, 10, 11, 12, 13};
  const std::vector<int> shift = {1, -1};
  const auto d = destagger<std::uint16_t>(staggered, 2, 4, shift);
  // destaggered[u][c] = staggered[u][(c − shift) mod W]
  EXPECT_EQ(d, (std::vector<std::uint16_t>{3, 0, 1, 2, 11, 12, 13, 10}));
}

TEST(OusterDestagger, ShiftOfAFullWidthIsIdentity) {
  std::vector<std::uint32_t> img(3 * 8);
  std::iota(img.begin(), img.end(), 0U);
  const std::vector<int> shift = {0, 8, -16};
  EXPECT_EQ(destagger<std::uint32_t>(img, 3, 8, shift), img);
}

TEST(OusterImu, LegacyPacketsOfARealSensorAtRestMeasureOneG) {
  const fs::path pcap = kSdk / "OS-0-128-U1_v2.3.0_1024x10.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const OusterMetadata md = load_ouster_metadata(kSdk / "OS-0-128-U1_v2.3.0_1024x10.json");
  auto cap = read_ouster_capture(pcap.string(), md.udp_port_lidar, md.udp_port_imu);
  ASSERT_TRUE(cap.ok());
  ASSERT_EQ(cap->imu_packets.size(), 10U);
  std::uint64_t previous = 0;
  double mean_norm = 0;
  for (const auto& p : cap->imu_packets) {
    auto m = decode_ouster_legacy_imu_packet(p);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const auto& a = m->acceleration_m_s2;
    // The spinning OS0 shakes its IMU: single samples read up to 1.05 g.
    EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 9.81, 1.0);
    mean_norm += std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / 10.0;
    for (const double w : m->angular_velocity_rad_s) EXPECT_LT(std::abs(w), 0.05);  // < 3 deg/s
    EXPECT_EQ(m->timestamp_ns, m->gyro_timestamp_ns);
    EXPECT_GT(m->timestamp_ns, previous);
    previous = m->timestamp_ns;
    const ImuSample s = to_sensor_frame(*m, md, Time::from_ns(0));
    EXPECT_NEAR(s.linear_acceleration_m_s2.norm(), std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 1e-9);
  }
  EXPECT_NEAR(mean_norm, 9.81, 0.4);
  EXPECT_FALSE(decode_ouster_legacy_imu_packet(std::vector<std::byte>(47)).ok());
}

TEST(OusterImu, NmeaProfilePacketsOfZoneMonitorFirmwareDecode) {
  const fs::path pcap = kSdk / "imu_zm_no_lidar.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const OusterMetadata md = load_ouster_metadata(kSdk / "imu_zm_no_lidar_0.json");
  ASSERT_EQ(md.udp_profile_imu, OusterImuProfile::kAccel32Gyro32Nmea);
  auto cap = read_ouster_capture(pcap.string(), md.udp_port_lidar, md.udp_port_imu);
  ASSERT_TRUE(cap.ok());
  ASSERT_EQ(cap->imu_packets.size(), 8U);
  for (const auto& p : cap->imu_packets) {
    auto r = decode_ouster_nmea_imu_packet(p);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->init_id, md.initialization_id);
    ASSERT_EQ(r->measurements.size(), 8U);  // imu_measurements_per_packet
    for (const auto& m : r->measurements) {
      EXPECT_TRUE(m.valid);
      const auto& a = m.acceleration_m_s2;  // already m/s²
      EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 9.81, 0.5);
    }
  }
  std::vector<std::byte> bad(cap->imu_packets[0].begin(), cap->imu_packets[0].end());
  bad.pop_back();
  EXPECT_FALSE(decode_ouster_nmea_imu_packet(bad).ok());
  bad.push_back(std::byte{0});
  bad[0] = std::byte{1};
  EXPECT_FALSE(decode_ouster_nmea_imu_packet(bad).ok());
}

}  // namespace
}  // namespace cairn::drivers
