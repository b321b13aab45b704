// The bGeigie serial stream parser on the real Safecast logs fed in chunks of any size: the same
// readings and rejected lines as line-by-line parsing; overlong lines are discarded and counted.

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/dosimeter/bgeigie_stream_parser.h"

namespace cairn::drivers {
namespace {

struct Collect final : BgeigieReadingSink {
  std::vector<BgeigieReading> readings;
  std::vector<Time> times;
  void on_reading(const BgeigieReading& reading, Time receive_time) override {
    readings.push_back(reading);
    times.push_back(receive_time);
  }
};

std::filesystem::path fixture(const char* name) {
  return std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "radiation-safecast-bgeigie" / name;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Feeds `text` in chunks of `chunk` bytes, chunk k received at k ms.
BgeigieStreamCounters feed(const std::string& text, std::size_t chunk, Collect& sink) {
  BgeigieStreamParser parser;
  const auto* bytes = reinterpret_cast<const std::byte*>(text.data());
  for (std::size_t offset = 0, k = 0; offset < text.size(); offset += chunk, ++k) {
    parser.feed(std::span<const std::byte>(bytes + offset, std::min(chunk, text.size() - offset)),
                Time::from_ns(static_cast<std::int64_t>(k) * 1'000'000), sink);
  }
  return parser.counters();
}

TEST(BgeigieStreamParser, RealLogsInAnyChunkSizeGiveTheLineByLineReadings) {
  if (!std::filesystem::exists(fixture("bgeigie_nyc.log"))) GTEST_SKIP() << "missing fixtures";
  const std::string text = read_all(fixture("bgeigie_nyc.log"));
  Collect whole;
  const BgeigieStreamCounters c = feed(text, text.size(), whole);
  // The Mini log holds 29 sentences (dosimeter_bgeigie_log_line_test); its last has no '\n', and on a
  // serial line an unterminated line is still arriving: 28.
  EXPECT_EQ(c.readings, 28U);
  EXPECT_EQ(c.rejected, 0U) << c.last_error;
  for (std::size_t chunk : {1U, 7U, 64U}) {
    Collect pieces;
    const BgeigieStreamCounters p = feed(text, chunk, pieces);
    ASSERT_EQ(pieces.readings.size(), whole.readings.size()) << chunk;
    for (std::size_t i = 0; i < pieces.readings.size(); ++i) {
      EXPECT_EQ(pieces.readings[i].time, whole.readings[i].time);
      EXPECT_EQ(pieces.readings[i].counts_per_minute, whole.readings[i].counts_per_minute);
    }
    EXPECT_EQ(p.lines, c.lines);
  }
  // Stamped with the chunk that completed the line.
  Collect bytewise;
  (void)feed(text, 1, bytewise);
  const std::size_t first_end = text.find('\n', text.find("$BMRDD"));
  EXPECT_EQ(bytewise.times.front(), Time::from_ns(static_cast<std::int64_t>(first_end) * 1'000'000));
}

TEST(BgeigieStreamParser, DamagedRealLinesAreCountedByLineAndTheStreamGoesOn) {
  if (!std::filesystem::exists(fixture("malformed_bgeigie.log"))) GTEST_SKIP() << "missing fixtures";
  Collect sink;
  const BgeigieStreamCounters c = feed(read_all(fixture("malformed_bgeigie.log")), 13, sink);
  EXPECT_EQ(c.readings, 6U);
  EXPECT_EQ(c.rejected, 4U);  // lines 6-9
  EXPECT_EQ(c.last_error.rfind("line 9,", 0), 0U) << c.last_error;
}

TEST(BgeigieStreamParser, AnOverlongLineIsDiscardedToItsEnd) {
  std::string text(1000, 'x');
  text += "\n# comment\n\n";
  Collect sink;
  const BgeigieStreamCounters c = feed(text, 100, sink);
  EXPECT_EQ(c.lines, 3U);
  EXPECT_EQ(c.overlong, 1U);
  EXPECT_EQ(c.rejected, 1U);
  EXPECT_EQ(c.comments, 2U);
  EXPECT_EQ(c.last_error, "line 1: longer than 256 bytes");
}

}  // namespace
}  // namespace cairn::drivers
