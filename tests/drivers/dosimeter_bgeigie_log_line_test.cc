// The bGeigie log line parser and writer, on the Safecast fixtures in
// ../shared/data/radiation-safecast-bgeigie (real logs, two of them with damaged lines).

#include <cstddef>
#include <cstdio>
#include <fstream>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"

namespace cairn::drivers {
namespace {

struct ParsedFile {
  std::vector<BgeigieReading> readings;
  std::vector<std::size_t> error_lines;
  std::vector<std::string> errors;
  std::size_t comments = 0;
};

ParsedFile parse_file(const std::filesystem::path& path) {
  ParsedFile out;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const Result<BgeigieLine> parsed = parse_bgeigie_line(line, number);
    if (!parsed) {
      out.error_lines.push_back(number);
      out.errors.push_back(parsed.error().message);
    } else if (parsed->kind == BgeigieLineKind::kReading) {
      out.readings.push_back(parsed->reading);
    } else if (parsed->kind == BgeigieLineKind::kComment) {
      ++out.comments;
    }
  }
  return out;
}

std::filesystem::path fixture(const char* name) {
  return std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "radiation-safecast-bgeigie" / name;
}

// Counts from text tools (grep -c '^\$' / '^#'), the values read off the files by eye.
TEST(BgeigieLogLine, RealClassicAndMiniLogsParseCompletely) {
  if (!std::filesystem::exists(fixture("bgeigie.log"))) GTEST_SKIP() << "missing " << fixture("bgeigie.log");
  const ParsedFile classic = parse_file(fixture("bgeigie.log"));  // CRLF line ends, lower-case checksums
  EXPECT_TRUE(classic.errors.empty()) << classic.errors.front();
  ASSERT_EQ(classic.readings.size(), 23U);
  EXPECT_EQ(classic.comments, 19U);
  const BgeigieReading& first = classic.readings.front();
  EXPECT_EQ(first.model, 'G');
  EXPECT_EQ(first.device_id, 2U);
  EXPECT_EQ(first.time.ns(), 1309873908LL * 1'000'000'000LL);  // 2011-07-05T13:51:48Z
  EXPECT_EQ(first.counts_per_minute, 7U);
  EXPECT_EQ(first.counts_in_5_s, 3U);
  EXPECT_EQ(first.total_counts, 7U);
  EXPECT_FALSE(first.counts_valid);
  EXPECT_NEAR(first.position.latitude_deg, 35.0 + 38.5284 / 60.0, 1e-9);
  EXPECT_NEAR(first.position.longitude_deg, 139.0 + 43.1506 / 60.0, 1e-9);
  EXPECT_DOUBLE_EQ(first.position.altitude_m, 93.0);
  EXPECT_FALSE(first.position.valid);
  const BgeigieReading& last = classic.readings.back();
  EXPECT_EQ(last.counts_per_minute, 41U);
  EXPECT_TRUE(last.counts_valid);
  EXPECT_NEAR(last.dose_rate_usv_per_h(), 41.0 / 334.0, 1e-12);
  for (std::size_t i = 1; i < classic.readings.size(); ++i) {
    EXPECT_GT(classic.readings[i].time, classic.readings[i - 1].time) << i;
    EXPECT_GE(classic.readings[i].total_counts, classic.readings[i - 1].total_counts) << i;
  }

  const ParsedFile mini = parse_file(fixture("bgeigie_nyc.log"));
  EXPECT_TRUE(mini.errors.empty()) << mini.errors.front();
  ASSERT_EQ(mini.readings.size(), 29U);
  EXPECT_EQ(mini.readings.back().model, 'M');
  EXPECT_EQ(mini.readings.back().device_id, 28U);
  EXPECT_EQ(mini.readings.back().counts_per_minute, 39U);
  EXPECT_EQ(mini.readings.back().total_counts, 97U);
  EXPECT_NEAR(mini.readings.back().position.longitude_deg, -(73.0 + 55.3557 / 60.0), 1e-9);  // W
  EXPECT_TRUE(mini.readings.back().position.valid);
}

TEST(BgeigieLogLine, DamagedRealLinesAreRejectedWithTheirLineAndTheRestKept) {
  if (!std::filesystem::exists(fixture("malformed_bgeigie.log"))) GTEST_SKIP() << "missing fixtures";
  // Lines 6-9: a '>' in a longitude and a 'U' hemisphere, a lower-case sentence name, a '-' after the
  // checksum, two sentences run together.
  const ParsedFile malformed = parse_file(fixture("malformed_bgeigie.log"));
  EXPECT_EQ(malformed.readings.size(), 6U);
  EXPECT_EQ(malformed.error_lines, (std::vector<std::size_t>{6, 7, 8, 9}));
  for (const std::string& e : malformed.errors) EXPECT_EQ(e.rfind("line ", 0), 0U) << e;
  EXPECT_NE(malformed.errors[2].find("characters after the checksum"), std::string::npos) << malformed.errors[2];

  // A GPS sentence spliced into an altitude (line 11), a line cut off at the end of the file (18); the
  // minus sign before a western longitude ("-8312.4727,W") is accepted: the letter decides.
  const ParsedFile corrupted = parse_file(fixture("bgeigie_with_corruption.log"));
  EXPECT_EQ(corrupted.readings.size(), 7U);
  EXPECT_EQ(corrupted.error_lines, (std::vector<std::size_t>{11, 18}));
  ASSERT_FALSE(corrupted.readings.empty());
  EXPECT_NEAR(corrupted.readings.front().position.longitude_deg, -(83.0 + 12.4727 / 60.0), 1e-9);
  EXPECT_NE(corrupted.errors.back().find("no checksum"), std::string::npos) << corrupted.errors.back();
}

TEST(BgeigieLogLine, ErrorsNameTheColumnAndTheField) {
  const std::string good = "$BNRDD,202,2012-07-23T01:49:07Z,33,4,34,A,4232.4106,N,-8312.4727,W,224.70,A,300,5*7A";
  ASSERT_TRUE(parse_bgeigie_line(good, 1));
  const auto error_of = [](const std::string& line) {
    const Result<BgeigieLine> r = parse_bgeigie_line(line, 12);
    return r ? std::string("accepted") : r.error().message;
  };
  EXPECT_NE(error_of(good.substr(0, good.size() - 1) + "B").find("checksum mismatch: the line says 7B, its bytes give 7A"),
            std::string::npos);
  EXPECT_EQ(error_of("GPRMC,1*00").rfind("line 12, column 1: not a bGeigie sentence", 0), 0U);
  EXPECT_NE(error_of("$BNRDD,202").find("no checksum"), std::string::npos);
  EXPECT_NE(error_of("$BNRDD,202*4").find("truncated checksum"), std::string::npos);
  EXPECT_NE(error_of("$BNRDD,202*ZZ").find("malformed checksum"), std::string::npos);
  EXPECT_NE(error_of("$BNRDD,202*42").find("too few fields"), std::string::npos);  // the right checksum of "BNRDD,202"
  // Fields with the checksum recomputed, so that the field check is what fails.
  const auto with_checksum = [](std::string body) {
    unsigned sum = 0;
    for (const char c : body) sum ^= static_cast<unsigned char>(c);
    char tail[8];
    std::snprintf(tail, sizeof tail, "*%02X", sum);
    return "$" + body + tail;
  };
  EXPECT_NE(error_of(with_checksum("BNRDD,202,2012-02-30T01:49:07Z,33,4,34,A,4232.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("column 12: time"),
            std::string::npos);  // 30 February
  EXPECT_NE(error_of(with_checksum("BNRDD,202,2507-07-23T01:49:07Z,33,4,34,A,4232.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("time"),
            std::string::npos);  // beyond 64-bit nanoseconds (found by the fuzz target)
  EXPECT_NE(error_of(with_checksum("BNRDD,202,2012-07-23T01:49:07Z,-3,4,34,A,4232.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("CPM"),
            std::string::npos);
  EXPECT_NE(error_of(with_checksum("BNRDD,202,2012-07-23T01:49:07Z,33,4,34,A,4272.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("latitude"),
            std::string::npos);  // 72 minutes
  EXPECT_NE(error_of(with_checksum("BNRDD,202,2012-07-23T01:49:07Z,33,4,34,X,4232.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("CPM validity"),
            std::string::npos);
  EXPECT_NE(error_of(with_checksum("BXRDD,202,2012-07-23T01:49:07Z,33,4,34,A,4232.4106,N,08312.4727,W,224.70,A,300,5"))
                .find("unknown sentence"),
            std::string::npos);
  const Result<BgeigieLine> comment = parse_bgeigie_line("# format=1.3.4nano\r", 1);
  ASSERT_TRUE(comment);
  EXPECT_EQ(comment->kind, BgeigieLineKind::kComment);
  const Result<BgeigieLine> blank = parse_bgeigie_line("  \r", 2);
  ASSERT_TRUE(blank);
  EXPECT_EQ(blank->kind, BgeigieLineKind::kBlank);
}

TEST(BgeigieLogLine, WrittenLinesParseBackToTheReading) {
  BgeigieReading r;
  r.model = 'N';
  r.device_id = 3001;
  r.time = Time::from_ns(1766620800LL * 1'000'000'000LL + 45LL * 1'000'000'000LL);  // 2025-12-25T00:00:45Z
  r.counts_per_minute = 1234;
  r.counts_in_5_s = 101;
  r.total_counts = 987654321;
  r.counts_valid = true;
  r.position = {-33.8688, 151.2093, 12.5, true};
  std::string out;
  ASSERT_TRUE(append_bgeigie_line(r, out, "7,1.1"));
  EXPECT_EQ(out.rfind("$BNRDD,3001,2025-12-25T00:00:45Z,1234,101,987654321,A,3352.1280,S,15112.5580,E,12.50,A,7,1.1*", 0),
            0U)
      << out;
  ASSERT_EQ(out.substr(out.size() - 2), "\r\n");
  const Result<BgeigieLine> back = parse_bgeigie_line(std::string_view(out).substr(0, out.size() - 1), 1);
  ASSERT_TRUE(back) << back.error().message;
  const BgeigieReading& b = back->reading;
  EXPECT_EQ(b.time, r.time);
  EXPECT_EQ(b.counts_per_minute, r.counts_per_minute);
  EXPECT_EQ(b.total_counts, r.total_counts);
  EXPECT_NEAR(b.position.latitude_deg, r.position.latitude_deg, 1e-6);
  EXPECT_NEAR(b.position.longitude_deg, r.position.longitude_deg, 1e-6);

  std::string nothing;
  EXPECT_FALSE(append_bgeigie_line(r, nothing, "1*2"));
  r.model = 'X';
  EXPECT_FALSE(append_bgeigie_line(r, nothing));
  EXPECT_TRUE(nothing.empty());
}

}  // namespace
}  // namespace cairn::drivers
