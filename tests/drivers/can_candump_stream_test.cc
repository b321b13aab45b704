// CandumpStreamSplitter: a live `candump -L` byte stream in chunks of any size -> CAN wire frames.

#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/candump_stream_splitter.h"

namespace cairn::drivers {
namespace {

struct CollectedFrame {
  std::vector<std::byte> wire;
  CanFrame frame;
  Time log_time;
  std::uint64_t line_number = 0;
};

struct Collector final : CandumpStreamSink {
  std::vector<CollectedFrame> frames;
  void on_frame(const CandumpStreamFrame& f) override {
    frames.push_back({std::vector<std::byte>(f.wire.begin(), f.wire.end()), f.frame, f.log_time, f.line_number});
  }
};

std::span<const std::byte> bytes_of(std::string_view text) {
  return {reinterpret_cast<const std::byte*>(text.data()), text.size()};
}

constexpr std::string_view kThreeLines =
    "(1700000000.123456) can0 080#\n"
    "(1700000000.123500) can0 181#E8030000F4010000\n"
    "(1700000000.223456) can0 701#05\n";

TEST(CandumpStreamSplitter, DeliversTheSameFramesWhateverTheChunking) {
  CandumpStreamSplitter whole;
  Collector all_at_once;
  whole.feed(bytes_of(kThreeLines), all_at_once);
  ASSERT_EQ(all_at_once.frames.size(), 3U);

  for (const std::size_t chunk : {1U, 2U, 7U, 29U}) {
    CandumpStreamSplitter splitter;
    Collector c;
    for (std::size_t at = 0; at < kThreeLines.size(); at += chunk) {
      splitter.feed(bytes_of(kThreeLines.substr(at, chunk)), c);
    }
    ASSERT_EQ(c.frames.size(), 3U) << "chunk " << chunk;
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(c.frames[i].wire, all_at_once.frames[i].wire) << "chunk " << chunk << " frame " << i;
      EXPECT_EQ(c.frames[i].line_number, i + 1);
    }
    EXPECT_EQ(splitter.stats().lines, 3U);
    EXPECT_EQ(splitter.stats().rejected_lines(), 0U);
  }
}

TEST(CandumpStreamSplitter, AFrameIsTheSocketCanWireStruct) {
  CandumpStreamSplitter splitter;
  Collector c;
  splitter.feed(bytes_of("(1700000000.123500) can0 181#E8030000F4010000\n"), c);
  ASSERT_EQ(c.frames.size(), 1U);
  ASSERT_EQ(c.frames[0].wire.size(), 16U);  // struct can_frame
  std::uint32_t can_id = 0;
  std::memcpy(&can_id, c.frames[0].wire.data(), 4);
  EXPECT_EQ(can_id, 0x181U);
  EXPECT_EQ(static_cast<std::uint8_t>(c.frames[0].wire[4]), 8);  // len
  EXPECT_EQ(static_cast<std::uint8_t>(c.frames[0].wire[8]), 0xE8);
  EXPECT_EQ(static_cast<std::uint8_t>(c.frames[0].wire[12]), 0xF4);
  EXPECT_EQ(c.frames[0].log_time.ns(), 1700000000'123500000);
  const auto decoded = decode_wire_frame(c.frames[0].wire);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(*decoded, c.frames[0].frame);
}

TEST(CandumpStreamSplitter, HoldsAPartialLineUntilItsNewlineArrives) {
  CandumpStreamSplitter splitter;
  Collector c;
  splitter.feed(bytes_of("(1700000000.123456) can0 18"), c);
  EXPECT_TRUE(c.frames.empty());
  EXPECT_EQ(splitter.stats().lines, 0U);
  splitter.feed(bytes_of("1#0102\n(1700000000.1"), c);
  ASSERT_EQ(c.frames.size(), 1U);
  EXPECT_EQ(c.frames[0].frame.id, 0x181U);
  EXPECT_EQ(c.frames[0].frame.len, 2);
  splitter.feed(bytes_of("23457) can0 182#03\n"), c);
  ASSERT_EQ(c.frames.size(), 2U);
  EXPECT_EQ(c.frames[1].frame.id, 0x182U);
}

TEST(CandumpStreamSplitter, CountsABadLineWithItsLineNumberAndGoesOn) {
  CandumpStreamSplitter splitter;
  Collector c;
  splitter.feed(bytes_of("(1700000000.123456) can0 080#\n"
                         "(1700000000.123457) can0 18Z#0102\n"
                         "\n"
                         "(1700000000.123458) can0 182#03\n"),
                c);
  ASSERT_EQ(c.frames.size(), 2U);
  EXPECT_EQ(c.frames[1].line_number, 4U);
  const CandumpStreamStats& s = splitter.stats();
  EXPECT_EQ(s.lines, 4U);
  EXPECT_EQ(s.malformed_lines, 1U);
  EXPECT_EQ(s.blank_lines, 1U);
  EXPECT_EQ(s.last_error_line, 2U);
  EXPECT_NE(s.last_error.find("line 2"), std::string::npos) << s.last_error;
}

TEST(CandumpStreamSplitter, DiscardsAnOverlongLineUpToItsNewline) {
  CandumpStreamSplitter splitter;
  Collector c;
  const std::string garbage(3 * kCandumpMaxLineBytes, 'x');
  splitter.feed(bytes_of(garbage), c);
  splitter.feed(bytes_of("\n(1700000000.123458) can0 182#03\n"), c);
  ASSERT_EQ(c.frames.size(), 1U);
  EXPECT_EQ(c.frames[0].frame.id, 0x182U);
  EXPECT_EQ(splitter.stats().overlong_lines, 1U);
  EXPECT_EQ(splitter.stats().last_error_line, 1U);
}

TEST(CandumpStreamSplitter, CanFdLineIsA72ByteFrameOnlyWithFdFrames) {
  const std::string_view fd_line = "(1700000000.123456) can0 123##3112233445566778899AABBCC\n";
  CandumpStreamSplitter fd(CandumpStreamSplitterOptions{true});
  Collector c;
  fd.feed(bytes_of(fd_line), c);
  ASSERT_EQ(c.frames.size(), 1U);
  EXPECT_EQ(c.frames[0].wire.size(), 72U);  // struct canfd_frame
  EXPECT_TRUE(c.frames[0].frame.fd);
  EXPECT_EQ(c.frames[0].frame.fd_flags, kCanFdBrs | kCanFdEsi);
  EXPECT_EQ(c.frames[0].frame.len, 12);
  EXPECT_EQ(static_cast<std::uint8_t>(c.frames[0].wire[8 + 11]), 0xCC);

  CandumpStreamSplitter classic;
  Collector none;
  classic.feed(bytes_of(fd_line), none);
  EXPECT_TRUE(none.frames.empty());
  EXPECT_EQ(classic.stats().fd_refused, 1U);
  EXPECT_EQ(classic.stats().rejected_lines(), 1U);
}

TEST(CandumpStreamSplitter, DiscardedPartialLineDoesNotMergeWithTheNextStream) {
  CandumpStreamSplitter splitter;
  Collector c;
  splitter.feed(bytes_of("(1700000000.123456) can0 181#01"), c);  // writer went away mid-line
  splitter.discard_partial_line();
  splitter.feed(bytes_of("(1700000001.000000) can0 182#02\n"), c);
  ASSERT_EQ(c.frames.size(), 1U);
  EXPECT_EQ(c.frames[0].frame.id, 0x182U);
  EXPECT_EQ(splitter.stats().rejected_lines(), 0U);
}

TEST(CandumpStreamSplitter, DropcountNotesAreCountedNotDelivered) {
  CandumpStreamSplitter splitter;
  Collector c;
  splitter.feed(bytes_of("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)\n"), c);
  EXPECT_TRUE(c.frames.empty());
  EXPECT_EQ(splitter.stats().dropcount_lines, 1U);
  EXPECT_EQ(splitter.stats().dropped_frames, 3U);
  EXPECT_EQ(splitter.stats().rejected_lines(), 0U);
}

}  // namespace
}  // namespace cairn::drivers
