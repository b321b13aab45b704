#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "xsens_test_support.h"

namespace cairn::drivers {
namespace {

using xsens_test::MtData2Builder;

XsensMtData2 decode(const std::vector<std::byte>& payload) {
  XsensMtData2 m;
  EXPECT_TRUE(decode_xsens_mtdata2(payload, m).clean());
  return m;
}

TEST(XsensImuSample, TakesRateOfTurnAccelerationAndSampleTimeFineAsDeviceTime) {
  const XsensMtData2 m = decode(MtData2Builder()
                                    .u32(0x1060, 51703123)
                                    .real(0x4020, {0.5, -7.25, -1.25})
                                    .real(0x8020, {-0.25, 0.125, 0.0625})
                                    .bytes());
  const auto s = to_imu_sample(m, Time::from_ns(42));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->receive_time, Time::from_ns(42));
  ASSERT_TRUE(s->device_time.has_value());
  EXPECT_EQ(s->device_time->ns(), 5170312300000LL);  // 51 703 123 × 100 µs = 5170.3123 s
  EXPECT_EQ(s->linear_acceleration_m_s2, Eigen::Vector3d(0.5, -7.25, -1.25));
  EXPECT_EQ(s->angular_velocity_rad_s, Eigen::Vector3d(-0.25, 0.125, 0.0625));
  EXPECT_FALSE(s->orientation.has_value());
}

TEST(XsensImuSample, NeedsBothRateOfTurnAndAcceleration) {
  EXPECT_FALSE(to_imu_sample(decode(MtData2Builder().real(0x8020, {0, 0, 0}).bytes()), Time{}).has_value());
  EXPECT_FALSE(to_imu_sample(decode(MtData2Builder().real(0x4020, {0, 0, 0}).bytes()), Time{}).has_value());
}

TEST(XsensImuSample, ExpressesNedAndNwuOrientationsInEnu) {
  // Sensor yawed +30° about up in ENU. The same attitude in NED is yaw 60° (heading from north, z down),
  // in NWU −60° about up.
  const double deg = std::numbers::pi / 180.0;
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(30 * deg, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond ned(Eigen::Matrix3d((Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished() *
                                               expected.toRotationMatrix()));
  const Eigen::Quaterniond nwu(Eigen::AngleAxisd(-90 * deg, Eigen::Vector3d::UnitZ()) * expected);
  struct Case {
    std::uint16_t xdi;
    Eigen::Quaterniond q;
  };
  for (const Case& c : {Case{0x2013, expected}, Case{0x2017, ned}, Case{0x201B, nwu}}) {
    const XsensMtData2 m = decode(MtData2Builder().real(c.xdi, {c.q.w(), c.q.x(), c.q.y(), c.q.z()}).bytes());
    const auto q = xsens_orientation_enu(m);
    ASSERT_TRUE(q.has_value());
    EXPECT_NEAR(q->angularDistance(expected), 0.0, 1e-9) << std::hex << c.xdi;
  }
  // Euler angles: NED yaw 60° (roll 0, pitch 0) is the same attitude.
  const XsensMtData2 euler = decode(MtData2Builder().real(0x2037, {0, 0, 60}).bytes());
  ASSERT_TRUE(xsens_orientation_enu(euler).has_value());
  // NED with zero roll/pitch flips z: compare the forward axis only (yaw), which is what NED→ENU keeps.
  const Eigen::Vector3d forward = *xsens_orientation_enu(euler) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()), 30 * deg, 1e-9);
  const XsensMtData2 enu_euler = decode(MtData2Builder().real(0x2033, {0, 0, 30}).bytes());
  EXPECT_NEAR(xsens_orientation_enu(enu_euler)->angularDistance(expected), 0.0, 1e-9);
}

TEST(XsensSampleTimeUnwrapper, CountsWrapsOfTheU32Counter) {
  XsensSampleTimeUnwrapper clock;
  EXPECT_EQ(clock.unwrap(0xFFFFFF00U), 0xFFFFFF00ULL);
  EXPECT_EQ(clock.unwrap(0x00000010U), 0x100000010ULL);
  EXPECT_EQ(clock.unwrap(0xFFFFFFF0U), 0xFFFFFFF0ULL);  // a late sample from before the wrap
  EXPECT_EQ(clock.unwrap(0x00000100U), 0x100000100ULL);
  EXPECT_EQ(clock.unwrap(0x00000080U), 0x100000080ULL);  // small step back, same lap
  EXPECT_EQ(xsens_sample_time_fine_to_time(0x100000000ULL).ns(), 4294967296LL * 100000);
}

}  // namespace
}  // namespace cairn::drivers
