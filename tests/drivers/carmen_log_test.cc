#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "cairn/drivers/carmen/carmen_log_line.h"
#include "cairn/drivers/carmen/carmen_log_reader.h"

namespace cairn::drivers {
namespace {

constexpr double kPi = std::numbers::pi;

std::string radish_log(const std::string& name) {
  return std::string(CAIRN_SHARED_DATA_DIR) + "/radish-corrected-carmen-2d/" + name + "-corrected.log.gz";
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TEST(CarmenLogLine, ParsesFlaserWithImpliedBeamGeometry) {
  std::string line = "FLASER 180";
  for (int i = 0; i < 180; ++i) line.append(" ").append(std::to_string(1.0 + 0.01 * i));
  line += " 0.5 -0.25 0.1 1.5 2.5 -0.2 32.9068 pippo 32.9069";
  const auto parsed = parse_carmen_line(line, 7);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  ASSERT_EQ(parsed->kind, CarmenLineKind::kLaser);
  const CarmenLaser& laser = parsed->laser;
  EXPECT_EQ(laser.format, CarmenLaserFormat::kFlaser);
  ASSERT_EQ(laser.scan.size(), 180U);
  EXPECT_FLOAT_EQ(laser.scan.ranges_m[0], 1.0F);
  EXPECT_FLOAT_EQ(laser.scan.ranges_m[179], 2.79F);
  EXPECT_DOUBLE_EQ(laser.scan.angle_rad(0), -kPi / 2);
  EXPECT_NEAR(laser.scan.angle_rad(90), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(laser.laser_pose.translation().x(), 0.5);
  EXPECT_DOUBLE_EQ(laser.laser_pose.translation().y(), -0.25);
  EXPECT_DOUBLE_EQ(laser.laser_pose.angle_rad(), 0.1);
  EXPECT_DOUBLE_EQ(laser.robot_pose.translation().x(), 1.5);
  EXPECT_DOUBLE_EQ(laser.robot_pose.angle_rad(), -0.2);
  EXPECT_DOUBLE_EQ(laser.ipc_timestamp_s, 32.9068);
  EXPECT_DOUBLE_EQ(laser.logger_timestamp_s, 32.9069);
  EXPECT_EQ(laser.scan.stamp.ns(), 32906800000);
  EXPECT_EQ(laser.host, "pippo");
  EXPECT_EQ(laser.line_number, 7U);
}

TEST(CarmenLogLine, FlaserBeamSpacingFollowsBeamCount) {
  double start = 0;
  double step = 0;
  flaser_beam_geometry(181, start, step);
  EXPECT_NEAR(start + 180 * step, kPi / 2, 1e-12);
  flaser_beam_geometry(361, start, step);
  EXPECT_NEAR(start + 360 * step, kPi / 2, 1e-12);
  flaser_beam_geometry(360, start, step);
  EXPECT_NEAR(step, kPi / 360, 1e-15);
  flaser_beam_geometry(100, start, step);
  EXPECT_NEAR(start + 99 * step, kPi / 2, 1e-12);
}

TEST(CarmenLogLine, ParsesRobotLaser1WithRemissions) {
  const std::string line =
      "ROBOTLASER1 0 -1.5708 3.14159 0.0174533 81.9 0.01 0 3 1.0 2.0 81.9 2 0.3 0.4 "
      "1.0 2.0 0.5 0.9 1.9 0.5 0.2 -0.1 0.3 0.2 0.0 100.5 host 100.6";
  const auto parsed = parse_carmen_line(line, 1);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  const CarmenLaser& laser = parsed->laser;
  EXPECT_EQ(laser.format, CarmenLaserFormat::kRobotLaser1);
  ASSERT_EQ(laser.scan.size(), 3U);
  EXPECT_DOUBLE_EQ(laser.scan.angle_min_rad, -1.5708);
  EXPECT_DOUBLE_EQ(laser.scan.angle_increment_rad, 0.0174533);
  EXPECT_FLOAT_EQ(laser.scan.range_max_m, 81.9F);
  EXPECT_TRUE(laser.scan.is_valid(0));
  EXPECT_FALSE(laser.scan.is_valid(2));  // at max range = no return
  EXPECT_DOUBLE_EQ(laser.laser_pose.translation().x(), 1.0);
  EXPECT_DOUBLE_EQ(laser.robot_pose.translation().y(), 1.9);
  EXPECT_DOUBLE_EQ(laser.translational_velocity_mps, 0.2);
  EXPECT_DOUBLE_EQ(laser.rotational_velocity_radps, -0.1);
  EXPECT_DOUBLE_EQ(laser.ipc_timestamp_s, 100.5);
}

TEST(CarmenLogLine, ParsesOdomParamCommentAndOtherMessages) {
  const auto odom = parse_carmen_line("ODOM 1.5 -2 3.0 0.4 0.1 0 1.13486e+09 pippo 1.13486e+09", 3);
  ASSERT_TRUE(odom.ok()) << odom.error().message;
  ASSERT_EQ(odom->kind, CarmenLineKind::kOdometry);
  EXPECT_DOUBLE_EQ(odom->odometry.pose.translation().x(), 1.5);
  EXPECT_DOUBLE_EQ(odom->odometry.pose.angle_rad(), 3.0);
  EXPECT_DOUBLE_EQ(odom->odometry.translational_velocity_mps, 0.4);
  EXPECT_DOUBLE_EQ(odom->odometry.ipc_timestamp_s, 1.13486e9);

  const auto param = parse_carmen_line("PARAM robot_front_laser_max 80.99 1071078718.46 merci 1071078718.46", 1);
  ASSERT_TRUE(param.ok());
  EXPECT_EQ(param->kind, CarmenLineKind::kParam);
  EXPECT_EQ(param->param_name, "robot_front_laser_max");
  EXPECT_EQ(param->param_value, "80.99");

  EXPECT_EQ(parse_carmen_line("# PARAM param_name param_value", 2)->kind, CarmenLineKind::kComment);
  EXPECT_EQ(parse_carmen_line("  \r", 2)->kind, CarmenLineKind::kBlank);
  const auto neff = parse_carmen_line("NEFF 29.5", 2);
  ASSERT_TRUE(neff.ok());
  EXPECT_EQ(neff->kind, CarmenLineKind::kOther);
  EXPECT_EQ(neff->message_name, "NEFF");
}

TEST(CarmenLogLine, RejectsMalformedLinesNamingLineAndField) {
  const auto short_odom = parse_carmen_line("ODOM 1 2 3 0 0 0 5.0 host", 42);
  ASSERT_FALSE(short_odom.ok());
  EXPECT_NE(short_odom.error().message.find("line 42: ODOM"), std::string::npos) << short_odom.error().message;

  const auto bad_number = parse_carmen_line("ODOM 1 2 x 0 0 0 5.0 host 5.0", 9);
  ASSERT_FALSE(bad_number.ok());
  EXPECT_NE(bad_number.error().message.find("line 9"), std::string::npos);
  EXPECT_NE(bad_number.error().message.find("'x'"), std::string::npos) << bad_number.error().message;

  const auto missing_ranges = parse_carmen_line("FLASER 5 1 2 3 0 0 0 0 0 0 1.0 h 1.0", 3);
  ASSERT_FALSE(missing_ranges.ok());
  EXPECT_NE(missing_ranges.error().message.find("line 3: FLASER"), std::string::npos);

  EXPECT_FALSE(parse_carmen_line("FLASER -1 0 0 0 0 0 0 1 h 1", 1).ok());
  EXPECT_FALSE(parse_carmen_line("FLASER 1.5 0 0 0 0 0 0 1 h 1", 1).ok());
  EXPECT_FALSE(parse_carmen_line("ODOM nan 0 0 0 0 0 1 h 1", 1).ok());
  EXPECT_FALSE(parse_carmen_line("ODOM 0 0 0 0 0 0 1e300 h 1", 1).ok());
  EXPECT_FALSE(parse_carmen_line("ROBOTLASER1 0 -1.57 3.14 0.01 80 0.01 0 2 1 2 3 0.5", 1).ok());
  EXPECT_FALSE(parse_carmen_line("12 34", 1).ok());
  EXPECT_FALSE(parse_carmen_line("PARAM lonely", 1).ok());
}

TEST(CarmenLogReader, SeparatesReferenceOdomAfterLaserAndAssociatesByFileOrder) {
  const std::string text =
      "# comment\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"
      "ODOM 0 0 0 0 0 0 1.0 h 1.0\n"
      "ODOM 0.1 0 0 0 0 0 1.1 h 1.1\n"
      "FLASER 2 1 2 5 5 1 5 5 1 1.2 h 1.2\n"
      "ODOM 5 5 1 0 0 0 0 h 0\n"
      "NEFF 30\n"
      "ODOM 0.2 0 0 0 0 0 1.3 h 1.3\n"
      "FLASER 2 1 2 6 6 1 6 6 1 1.4 h 1.4\n";
  const auto log = parse_carmen_log(text);
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->counts.flaser, 2U);
  EXPECT_EQ(log->counts.odometry, 3U);
  EXPECT_EQ(log->counts.reference_odometry, 1U);
  EXPECT_EQ(log->counts.other_by_name.at("NEFF"), 1U);
  EXPECT_EQ(log->counts.comments, 1U);
  ASSERT_EQ(log->odometry_before_scan.size(), 2U);
  EXPECT_EQ(log->odometry_before_scan[0], 2U);
  EXPECT_EQ(log->odometry_before_scan[1], 3U);
  EXPECT_DOUBLE_EQ(log->reference_odometry[0].pose.translation().x(), 5.0);
  EXPECT_EQ(log->params.at("robot_frontlaser_offset"), "0.0");

  CarmenLogReaderOptions raw;
  raw.odometry_after_laser_is_reference = false;
  const auto raw_log = parse_carmen_log(text, raw);
  ASSERT_TRUE(raw_log.ok());
  EXPECT_EQ(raw_log->counts.odometry, 4U);
  EXPECT_EQ(raw_log->counts.reference_odometry, 0U);
}

TEST(CarmenLogReader, StopsAtMalformedLineOrCountsItWhenAskedTo) {
  const std::string text = "ODOM 0 0 0 0 0 0 1.0 h 1.0\nODOM 0 0\nODOM 0 0 0 0 0 0 1.0 h 1.0\n";
  const auto strict = parse_carmen_log(text);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().message.find("line 2: ODOM"), std::string::npos) << strict.error().message;

  CarmenLogReaderOptions lenient;
  lenient.skip_malformed_lines = true;
  const auto skipped = parse_carmen_log(text, lenient);
  ASSERT_TRUE(skipped.ok());
  EXPECT_EQ(skipped->counts.malformed, 1U);
  EXPECT_EQ(skipped->counts.odometry, 2U);
  EXPECT_NE(skipped->first_malformed_message.find("line 2"), std::string::npos);
}

TEST(CarmenLogReader, ReportsMissingFile) {
  const auto log = read_carmen_log("/nonexistent/cairn/none.log.gz");
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.error().message.find("cannot open"), std::string::npos);
}

TEST(CarmenLogReader, ReadsPlainTextFileToo) {
  const auto path = std::filesystem::temp_directory_path() / "cairn_carmen_plain_test.log";
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("ODOM 0.5 0 0 0 0 0 1.0 h 1.0\n", f);
    std::fclose(f);
  }
  const auto log = read_carmen_log(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->odometry.size(), 1U);
  EXPECT_DOUBLE_EQ(log->odometry[0].pose.translation().x(), 0.5);
}

TEST(CarmenLogReader, RejectsTruncatedGzipStream) {
  const std::string source = radish_log("aces");
  if (!std::filesystem::exists(source)) GTEST_SKIP() << "missing " << source;
  const auto path = std::filesystem::temp_directory_path() / "cairn_carmen_truncated_test.log.gz";
  std::filesystem::copy_file(source, path, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  const auto log = read_carmen_log(path.string());
  std::filesystem::remove(path);
  EXPECT_FALSE(log.ok());
}

struct RadishExpectation {
  const char* name;
  std::size_t scans;
  std::size_t beams;
  std::size_t odom_lines;  // all ODOM lines, including the reference ones after each scan
  std::size_t params;
  double first_range_m;
  double first_x, first_y, first_theta;
  double first_stamp_s;
};

class RadishLogs : public ::testing::TestWithParam<RadishExpectation> {};

TEST_P(RadishLogs, ReadsEveryLineWithExpectedCountsAndFirstScan) {
  const RadishExpectation& e = GetParam();
  const std::string path = radish_log(e.name);
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto log = read_carmen_log(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  const CarmenLogCounts& c = log->counts;
  EXPECT_EQ(c.malformed, 0U);
  EXPECT_EQ(c.flaser, e.scans);
  EXPECT_EQ(c.robotlaser1, 0U);
  EXPECT_EQ(c.odometry + c.reference_odometry, e.odom_lines);
  EXPECT_EQ(c.reference_odometry, e.scans);  // GMapping writes one after every scan
  EXPECT_EQ(c.params, e.params);
  EXPECT_EQ(c.other_by_name.at("NEFF"), e.scans);
  EXPECT_EQ(c.other, e.scans);
  ASSERT_EQ(log->scans.size(), e.scans);
  const CarmenLaser& first = log->scans.front();
  EXPECT_EQ(first.scan.size(), e.beams);
  EXPECT_FLOAT_EQ(first.scan.ranges_m.front(), static_cast<float>(e.first_range_m));
  EXPECT_DOUBLE_EQ(first.laser_pose.translation().x(), e.first_x);
  EXPECT_DOUBLE_EQ(first.laser_pose.translation().y(), e.first_y);
  EXPECT_NEAR(first.laser_pose.angle_rad(), wrap(e.first_theta), 1e-12);
  EXPECT_DOUBLE_EQ(first.ipc_timestamp_s, e.first_stamp_s);
  for (const CarmenLaser& s : log->scans) ASSERT_EQ(s.scan.size(), e.beams) << "line " << s.line_number;
  // The ODOM line after each scan repeats that scan's (corrected) pose: it is the reference.
  for (std::size_t i = 0; i < log->scans.size(); ++i) {
    const Rigid2d& a = log->scans[i].laser_pose;
    const Rigid2d& b = log->reference_odometry[i].pose;
    ASSERT_NEAR((a.translation() - b.translation()).norm(), 0.0, 1e-9) << "scan " << i;
    ASSERT_NEAR(wrap(a.angle_rad() - b.angle_rad()), 0.0, 1e-9) << "scan " << i;
  }
  // Association by file order is monotone and stays inside the odometry stream.
  for (std::size_t i = 1; i < log->odometry_before_scan.size(); ++i) {
    ASSERT_LE(log->odometry_before_scan[i - 1], log->odometry_before_scan[i]);
  }
  EXPECT_LE(log->odometry_before_scan.back(), log->odometry.size());
}

INSTANTIATE_TEST_SUITE_P(
    Shared, RadishLogs,
    ::testing::Values(RadishExpectation{"intel", 910, 180, 14541, 2, 1.09, 0.600266, -0.0320327, -0.354665, 32.9068},
                      RadishExpectation{"aces", 440, 180, 7814, 4, 6.66, 0.89706, -0.180771, -0.454003, 21.0199},
                      RadishExpectation{"csail", 406, 361, 2394, 119, 81.91, 0.154, 0.068, 0.562729, 1.13486e9},
                      RadishExpectation{"freiburg-079", 4791, 360, 9725, 187, 1.65, 0.00123601, -0.00106807,
                                        2.85e-05, 0.227623}),
    [](const ::testing::TestParamInfo<RadishExpectation>& p) {
      std::string n = p.param.name;
      for (char& ch : n) if (ch == '-') ch = '_';
      return n;
    });

}  // namespace
}  // namespace cairn::drivers
