#include <cmath>

#include <gtest/gtest.h>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "xsens_test_support.h"

namespace cairn::drivers {
namespace {

using xsens_test::FrameCollector;
using xsens_test::from_hex;
using xsens_test::MtData2Builder;

// The first message of the einride capture set 1, the one protocols.md §3.7 walks through.
constexpr const char* kWorkedExampleFrame =
    "FAFF3662 102002A986 1060040314ED53 10100C07440BE007E301140D2F1837 E020040180000740200CBC8E5466C0E82F10BF9AD29E"
    "40100CB935269FBD949930BC462346 80200CBB425C343B1068DF3AE1C7E5 8030103F800001B778C7F03738D82737107FEE F7";

TEST(XsensMtData2Decoder, ReproducesTheWorkedDecodeOfProtocolsSection3_7) {
  XbusFrameParser parser;
  FrameCollector sink;
  const auto bytes = from_hex(kWorkedExampleFrame);
  ASSERT_EQ(bytes.size(), 103U);
  parser.feed(bytes, sink);
  ASSERT_EQ(sink.frames.size(), 1U);
  const auto& frame = sink.frames[0];
  EXPECT_EQ(frame.mid, 0x36);
  EXPECT_EQ(frame.payload.size(), 0x62U);
  EXPECT_EQ(static_cast<unsigned>(frame.bytes.back()), 0xF7U);

  XsensMtData2 m;
  const XsensMtData2Report report = decode_xsens_mtdata2(frame.payload, m);
  EXPECT_TRUE(report.clean());
  ASSERT_TRUE(m.packet_counter && m.sample_time_fine && m.utc_time && m.status_word);
  EXPECT_EQ(*m.packet_counter, 43398);
  EXPECT_EQ(*m.sample_time_fine, 51703123U);
  EXPECT_EQ(m.utc_time->nanoseconds, 121900000U);
  EXPECT_EQ(m.utc_time->year, 2019);
  EXPECT_EQ(m.utc_time->month, 1);
  EXPECT_EQ(m.utc_time->day, 20);
  EXPECT_EQ(m.utc_time->hour, 13);
  EXPECT_EQ(m.utc_time->minute, 47);
  EXPECT_EQ(m.utc_time->second, 24);
  EXPECT_EQ(m.utc_time->flags, 0x37);
  EXPECT_EQ(*m.status_word, 0x01800007U);
  ASSERT_TRUE(m.acceleration && m.delta_v && m.rate_of_turn && m.delta_q);
  EXPECT_NEAR((*m.acceleration)[0], -0.01737, 5e-6);
  EXPECT_NEAR((*m.acceleration)[1], -7.2557, 5e-5);
  EXPECT_NEAR((*m.acceleration)[2], -1.2096, 5e-5);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR((*m.delta_v)[i], (*m.acceleration)[i] * 0.01, 1e-5);
  EXPECT_NEAR((*m.rate_of_turn)[0], -0.002966, 5e-7);
  EXPECT_NEAR((*m.rate_of_turn)[1], 0.002204, 5e-7);
  EXPECT_NEAR((*m.rate_of_turn)[2], 0.001723, 5e-7);
  EXPECT_EQ(m.acceleration->precision(), XsensPrecision::kFloat32);
  EXPECT_EQ(m.packet_count, 8U);
  EXPECT_EQ(m.order[0], 0x1020);
  EXPECT_EQ(m.order[7], 0x8030);
  EXPECT_FALSE(m.euler_angles.has_value());
}

TEST(XsensMtData2Decoder, DecodesEveryPrecisionExactly) {
  // Values representable in all four formats; negative ones exercise the fixed-point sign handling.
  const std::vector<double> values{-1.5, 0.25, -2047.75};
  for (const std::uint16_t precision : {0, 1, 2, 3}) {
    const auto xdi = static_cast<std::uint16_t>(0x4020 | precision);
    XsensMtData2 m;
    const auto payload = MtData2Builder().real(xdi, values).bytes();
    EXPECT_EQ(payload.size(), 3 + 3 * xsens_value_size(xsens_precision(xdi)));
    EXPECT_TRUE(decode_xsens_mtdata2(payload, m).clean()) << precision;
    ASSERT_TRUE(m.acceleration) << precision;
    EXPECT_EQ(m.acceleration->xdi, xdi);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ((*m.acceleration)[i], values[i]) << precision << " " << i;
  }
}

TEST(XsensMtData2Decoder, ReadsFixedPointFormatsBitExactly) {
  XsensMtData2 m;
  // FP12.20: 0xFFF00000 = −1.0; 0x00000001 = 2^-20. FP16.32: frac 0x80000000, int 0xFFFF = −0.5;
  // frac 0x00000001, int 0x7FFF = 32767 + 2^-32.
  const auto payload = MtData2Builder()
                           .raw(0x8021, from_hex("FFF00000 00000001 7FFFFFFF"))
                           .raw(0x2032, from_hex("80000000FFFF 000000017FFF 000000008000"))
                           .bytes();
  EXPECT_TRUE(decode_xsens_mtdata2(payload, m).clean());
  ASSERT_TRUE(m.rate_of_turn && m.euler_angles);
  EXPECT_EQ((*m.rate_of_turn)[0], -1.0);
  EXPECT_EQ((*m.rate_of_turn)[1], std::ldexp(1.0, -20));
  EXPECT_EQ((*m.rate_of_turn)[2], 2048.0 - std::ldexp(1.0, -20));
  EXPECT_EQ((*m.euler_angles)[0], -0.5);
  EXPECT_EQ((*m.euler_angles)[1], 32767.0 + std::ldexp(1.0, -32));
  EXPECT_EQ((*m.euler_angles)[2], -32768.0);
}

TEST(XsensMtData2Decoder, ReportsTheCoordinateSystemBitsOfEachOutput) {
  XsensMtData2 m;
  const auto payload = MtData2Builder()
                           .real(0x2010, {1, 0, 0, 0})           // quaternion ENU float32
                           .real(0x2037, {10, 20, 30})           // Euler NED float64
                           .real(0xD01A, {1, 2, 3})              // velocity NWU fp16.32
                           .bytes();
  EXPECT_TRUE(decode_xsens_mtdata2(payload, m).clean());
  ASSERT_TRUE(m.quaternion && m.euler_angles && m.velocity_xyz);
  EXPECT_EQ(m.quaternion->coordinates(), XsensCoordinates::kEnu);
  EXPECT_EQ(m.euler_angles->coordinates(), XsensCoordinates::kNed);
  EXPECT_EQ(m.euler_angles->precision(), XsensPrecision::kFloat64);
  EXPECT_EQ(m.velocity_xyz->coordinates(), XsensCoordinates::kNwu);
  EXPECT_EQ(m.velocity_xyz->precision(), XsensPrecision::kFp1632);
  EXPECT_EQ((*m.velocity_xyz)[2], 3.0);
}

TEST(XsensMtData2Decoder, DecodesEveryDataIdentifierOfTheTable) {
  std::vector<std::byte> sat = MtData2Builder::be(123456, 4);
  for (const int b : {2, 0, 0, 0, 0, 5, 40, 7, 2, 9, 33, 1}) sat.push_back(static_cast<std::byte>(b));
  std::vector<std::byte> pvt(94);
  for (std::size_t i = 0; i < pvt.size(); ++i) pvt[i] = static_cast<std::byte>(i);
  std::vector<std::byte> raw;
  for (int i = 0; i < 9; ++i) {
    const auto v = MtData2Builder::be(static_cast<std::uint64_t>(1000 + i), 2);
    raw.insert(raw.end(), v.begin(), v.end());
  }
  raw.push_back(std::byte{0xFF});
  raw.push_back(std::byte{0xF6});  // −10
  const auto payload = MtData2Builder()
                           .real(0x0810, {21.5})
                           .raw(0x1010, from_hex("07440BE0 07E3 01 14 0D 2F 18 37"))
                           .u16(0x1020, 7)
                           .u32(0x1030, 49662250)
                           .u32(0x1060, 51703123)
                           .u32(0x1070, 5170)
                           .real(0x2010, {0.5, -0.5, 0.5, -0.5})
                           .real(0x2020, {1, 2, 3, 4, 5, 6, 7, 8, 9})
                           .real(0x2030, {1, -2, 179})
                           .u32(0x3010, 101325)
                           .real(0x4010, {0.01, 0.02, 0.03})
                           .real(0x4020, {0.1, 0.2, 9.81})
                           .real(0x4030, {0.0, 0.1, 0.0})
                           .real(0x4040, {1.0, 2.0, 3.0})
                           .real(0x5022, {81.6678})
                           .real(0x5033, {3.3e6, 7.0e5, 5.3e6})
                           .real(0x5041, {57.679444, 11.882574})
                           .raw(0x7010, pvt)
                           .raw(0x7020, sat)
                           .real(0x8020, {0.001, -0.002, 0.003})
                           .real(0x8030, {1.0, 0.0, 0.0, 0.0})
                           .real(0x8040, {0.4, 0.5, 0.6})
                           .raw(0xA010, raw)
                           .real(0xC020, {0.9, 0.1, -0.3})
                           .real(0xD010, {0.5, 0.25, -0.125})
                           .u8(0xE010, 0x05)
                           .u32(0xE020, 0x01800007)
                           .bytes();
  XsensMtData2 m;
  const XsensMtData2Report report = decode_xsens_mtdata2(payload, m);
  EXPECT_TRUE(report.clean()) << report.first_bad_size_xdi << " " << report.first_unknown_xdi;
  EXPECT_EQ(m.packet_count, 27U);
  for (std::size_t i = 0; i < m.order_size(); ++i) EXPECT_NE(xsens_data_id_name(m.order[i]), nullptr);
  ASSERT_TRUE(m.temperature && m.utc_time && m.packet_counter && m.itow && m.sample_time_fine && m.sample_time_coarse);
  EXPECT_EQ((*m.temperature)[0], 21.5);
  EXPECT_EQ(m.utc_time->year, 2019);
  EXPECT_EQ(*m.itow, 49662250U);
  EXPECT_EQ(*m.sample_time_coarse, 5170U);
  ASSERT_TRUE(m.quaternion && m.rotation_matrix && m.euler_angles && m.baro_pressure);
  EXPECT_EQ((*m.rotation_matrix)[8], 9.0);
  EXPECT_EQ((*m.euler_angles)[2], 179.0);
  EXPECT_EQ(*m.baro_pressure, 101325U);
  ASSERT_TRUE(m.delta_v && m.acceleration && m.free_acceleration && m.acceleration_hr);
  EXPECT_EQ((*m.acceleration_hr)[2], 3.0);
  ASSERT_TRUE(m.altitude_ellipsoid && m.position_ecef && m.lat_lon);
  EXPECT_EQ(m.altitude_ellipsoid->precision(), XsensPrecision::kFp1632);
  EXPECT_NEAR((*m.altitude_ellipsoid)[0], 81.6678, 1e-9);
  EXPECT_EQ((*m.position_ecef)[1], 7.0e5);
  EXPECT_NEAR((*m.lat_lon)[0], 57.679444, 1e-6);
  ASSERT_TRUE(m.gnss_pvt_data && m.gnss_sat_info);
  EXPECT_EQ(m.gnss_pvt_data->itow_ms, 0x00010203U);
  EXPECT_EQ(m.gnss_pvt_data->year, 0x0405);
  EXPECT_EQ(m.gnss_pvt_data->edop, 0x5C5D);
  EXPECT_EQ(m.gnss_pvt_data->lon_1e7_deg, 0x18191A1B);
  EXPECT_EQ(m.gnss_sat_info->itow_ms, 123456U);
  EXPECT_EQ(m.gnss_sat_info->num_svs, 2);
  ASSERT_EQ(m.gnss_sat_info->satellite_count, 2U);
  EXPECT_EQ(m.gnss_sat_info->satellites[1].cno_dbhz, 33);
  ASSERT_TRUE(m.rate_of_turn && m.delta_q && m.rate_of_turn_hr && m.raw_acc_gyr_mag_temp);
  EXPECT_EQ(m.raw_acc_gyr_mag_temp->values[8], 1008);
  EXPECT_EQ(m.raw_acc_gyr_mag_temp->temperature, -10);
  ASSERT_TRUE(m.magnetic_field && m.velocity_xyz && m.status_byte && m.status_word);
  EXPECT_EQ((*m.velocity_xyz)[2], -0.125);
  EXPECT_EQ(*m.status_byte, 0x05);
  EXPECT_EQ(*m.status_word, 0x01800007U);
}

TEST(XsensMtData2Decoder, SkipsAndCountsUnknownIdentifiersAndWrongSizes) {
  const auto payload = MtData2Builder()
                           .raw(0x1234, from_hex("01 02 03"))          // not in the table
                           .u16(0x1020, 42)
                           .raw(0x4020, from_hex("00 00 00 00 00 00"))  // acceleration needs 12 bytes
                           .raw(0x5031, from_hex("00000000 00000000 00000000"))  // ECEF in fp12.20
                           .u16(0x1020, 43)                            // repeated counter
                           .bytes();
  XsensMtData2 m;
  const XsensMtData2Report report = decode_xsens_mtdata2(payload, m);
  EXPECT_TRUE(report.ok());
  EXPECT_FALSE(report.clean());
  EXPECT_EQ(report.unknown_packets, 1);
  EXPECT_EQ(report.first_unknown_xdi, 0x1234);
  EXPECT_EQ(report.bad_size_packets, 2);
  EXPECT_EQ(report.first_bad_size_xdi, 0x4020);
  EXPECT_EQ(report.duplicate_packets, 1);
  EXPECT_FALSE(m.acceleration.has_value());
  EXPECT_FALSE(m.position_ecef.has_value());
  ASSERT_TRUE(m.packet_counter);
  EXPECT_EQ(*m.packet_counter, 43);

  XsensMtData2Counters counters;
  counters.add(report);
  counters.add(report);
  EXPECT_EQ(counters.messages, 2U);
  EXPECT_EQ(counters.unknown_packets, 2U);
  EXPECT_EQ(counters.bad_size_packets, 4U);
}

TEST(XsensMtData2Decoder, StopsAtAPacketThatRunsPastThePayloadAndKeepsEarlierFields) {
  auto payload = MtData2Builder().u16(0x1020, 9).raw(0x1060, from_hex("00 00 00 01")).bytes();
  const std::size_t cut_at = 5;  // second packet's XDI
  payload.pop_back();
  XsensMtData2 m;
  XsensMtData2Report report = decode_xsens_mtdata2(payload, m);
  EXPECT_TRUE(report.truncated);
  EXPECT_EQ(report.truncated_at, cut_at);
  ASSERT_TRUE(m.packet_counter);
  EXPECT_FALSE(m.sample_time_fine.has_value());

  report = decode_xsens_mtdata2(from_hex("10 20"), m);  // a header shorter than 3 bytes
  EXPECT_TRUE(report.truncated);
  EXPECT_EQ(report.truncated_at, 0U);
  EXPECT_FALSE(m.packet_counter.has_value());  // `out` is reset for every message
}

TEST(XsensMtData2Decoder, AcceptsAnEmptyPayload) {
  XsensMtData2 m;
  EXPECT_TRUE(decode_xsens_mtdata2({}, m).clean());
  EXPECT_EQ(m.packet_count, 0U);
}

TEST(XsensDataIdName, NamesTheTableEntriesWhateverThePrecisionBits) {
  EXPECT_STREQ(xsens_data_id_name(0x1020), "PacketCounter");
  EXPECT_STREQ(xsens_data_id_name(0x8023), "RateOfTurn");
  EXPECT_STREQ(xsens_data_id_name(0x2036), "EulerAngles");
  EXPECT_STREQ(xsens_data_id_name(0xD010), "VelocityXYZ");
  EXPECT_EQ(xsens_data_id_name(0x1234), nullptr);
}

}  // namespace
}  // namespace cairn::drivers
