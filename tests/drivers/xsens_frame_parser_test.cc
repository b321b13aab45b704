#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"
#include "xsens_test_support.h"

// Counts heap allocations so the test can show that feeding frames does not allocate. The replacement
// operators pair malloc with free; GCC's mismatched-new-delete check cannot see that through inlining.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cairn::drivers {
namespace {

using xsens_test::CollectedFrame;
using xsens_test::FrameCollector;
using xsens_test::from_hex;
using xsens_test::to_hex;

std::vector<std::byte> payload_of(std::initializer_list<int> values) {
  std::vector<std::byte> v;
  for (const int x : values) v.push_back(static_cast<std::byte>(x));
  return v;
}

// Slow, obvious reference: at every 0xFA try to read one whole valid frame; take it and jump past
// it, otherwise move on by one byte.
std::vector<CollectedFrame> reference_parse(const std::vector<std::byte>& s) {
  std::vector<CollectedFrame> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto at = [&](std::size_t k) { return static_cast<unsigned>(s[k]); };
    bool taken = false;
    if (at(i) == 0xFA && i + 4 <= s.size() && at(i + 1) == 0xFF) {
      std::size_t header = 4;
      std::size_t len = at(i + 3);
      bool ok = true;
      if (len == 0xFF) {
        ok = i + 6 <= s.size();
        if (ok) {
          header = 6;
          len = at(i + 4) * 256 + at(i + 5);
          ok = len >= 255 && len <= 2048;
        }
      }
      if (ok && i + header + len + 1 <= s.size()) {
        unsigned sum = 0;
        for (std::size_t k = i + 1; k < i + header + len + 1; ++k) sum += at(k);
        if (sum % 256 == 0) {
          CollectedFrame f;
          f.bus_id = 0xFF;
          f.mid = static_cast<std::uint8_t>(at(i + 2));
          f.payload.assign(s.begin() + static_cast<long>(i + header), s.begin() + static_cast<long>(i + header + len));
          f.bytes.assign(s.begin() + static_cast<long>(i), s.begin() + static_cast<long>(i + header + len + 1));
          f.stream_offset = i;
          out.push_back(f);
          i += header + len + 1;
          taken = true;
        }
      }
    }
    if (!taken) ++i;
  }
  return out;
}

std::vector<CollectedFrame> parse_in_chunks(const std::vector<std::byte>& s, std::size_t chunk,
                                            XbusParserCounters* counters = nullptr) {
  XbusFrameParser parser;
  FrameCollector sink;
  for (std::size_t i = 0; i < s.size(); i += chunk) {
    parser.feed(std::span<const std::byte>(s).subspan(i, std::min(chunk, s.size() - i)), sink);
  }
  parser.finish(sink);
  if (counters != nullptr) *counters = parser.counters();
  return sink.frames;
}

TEST(XbusFrame, EncodesTheReadyMadeFramesOfTheProtocolTable) {
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kReqDeviceId)), "faff000001");
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kGoToConfig)), "faff3000d1");
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kGoToMeasurement)), "faff1000f1");
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kReset)), "faff4000c1");
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kWakeUpAck)), "faff3f00c2");
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kSetOutputConfiguration)), "faffc00041");
  EXPECT_EQ(to_hex(make_xbus_frame(0x1C)), "faff1c00e5");
  EXPECT_EQ(to_hex(make_xbus_frame(0x12)), "faff1200ef");
  EXPECT_EQ(to_hex(make_xbus_frame(0x18, payload_of({0x80}))), "faff18018068");
  // §3.6 example: PacketCounter + SampleTimeFine max, quaternion/acc/gyro 100 Hz.
  EXPECT_EQ(to_hex(make_xbus_frame(xbus_mid::kSetOutputConfiguration, from_hex("1020FFFF1060FFFF2010006440200064"
                                                                               "80200064"))),
            "faffc014" "1020ffff1060ffff20100064402000648020006435");
}

TEST(XbusFrame, UsesTheExtendedLengthAbove254Bytes) {
  const std::vector<std::byte> payload(300, std::byte{0x5A});
  const std::vector<std::byte> frame = make_xbus_frame(xbus_mid::kMtData2, payload);
  ASSERT_EQ(frame.size(), 6U + 300U + 1U);
  EXPECT_EQ(to_hex(std::span(frame).first(6)), "faff36ff012c");
  unsigned sum = 0;
  for (std::size_t i = 1; i < frame.size(); ++i) sum += static_cast<unsigned>(frame[i]);
  EXPECT_EQ(sum % 256, 0U);
  EXPECT_TRUE(make_xbus_frame(xbus_mid::kMtData2, std::vector<std::byte>(2049)).empty());
}

TEST(XbusFrameParser, DeliversStandardAndExtendedFramesWithPayloadAndOffset) {
  std::vector<std::byte> stream = make_xbus_frame(xbus_mid::kGoToConfigAck);
  const std::vector<std::byte> big(1000, std::byte{0xFA});  // preamble bytes inside the payload
  const std::vector<std::byte> ext = make_xbus_frame(xbus_mid::kMtData2, big);
  stream.insert(stream.end(), ext.begin(), ext.end());
  XbusFrameParser parser;
  FrameCollector sink;
  parser.feed(stream, sink);
  ASSERT_EQ(sink.frames.size(), 2U);
  EXPECT_EQ(sink.frames[0].mid, xbus_mid::kGoToConfigAck);
  EXPECT_TRUE(sink.frames[0].payload.empty());
  EXPECT_EQ(sink.frames[1].mid, xbus_mid::kMtData2);
  EXPECT_EQ(sink.frames[1].payload, big);
  EXPECT_EQ(sink.frames[1].stream_offset, 5U);
  EXPECT_EQ(parser.counters().frames, 2U);
  EXPECT_EQ(parser.counters().total_rejected(), 0U);
  EXPECT_EQ(parser.counters().bytes_skipped, 0U);
  EXPECT_EQ(parser.buffered_bytes(), 0U);
}

TEST(XbusFrameParser, SkipsGarbageBetweenFramesAndCountsIt) {
  std::vector<std::byte> stream = from_hex("00 11 22 33");
  const auto frame = make_xbus_frame(xbus_mid::kGoToMeasurementAck);
  stream.insert(stream.end(), frame.begin(), frame.end());
  const auto tail = from_hex("44 55");
  stream.insert(stream.end(), tail.begin(), tail.end());
  stream.insert(stream.end(), frame.begin(), frame.end());
  XbusParserCounters counters;
  const auto frames = parse_in_chunks(stream, 3, &counters);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].stream_offset, 4U);
  EXPECT_EQ(frames[1].stream_offset, 11U);
  EXPECT_EQ(counters.bytes_skipped, 6U);
  EXPECT_EQ(counters.bytes_fed, stream.size());
}

TEST(XbusFrameParser, RejectsABadChecksumWithItsOffsetAndKeepsTheNextFrame) {
  std::vector<std::byte> bad = make_xbus_frame(xbus_mid::kMtData2, from_hex("10 20 02 A9 86"));
  bad.back() ^= std::byte{0x01};
  std::vector<std::byte> stream = from_hex("01 02");
  stream.insert(stream.end(), bad.begin(), bad.end());
  const auto good = make_xbus_frame(xbus_mid::kMtData2, from_hex("10 20 02 A9 87"));
  stream.insert(stream.end(), good.begin(), good.end());
  XbusFrameParser parser;
  FrameCollector sink;
  parser.feed(stream, sink);
  ASSERT_EQ(sink.frames.size(), 1U);
  EXPECT_EQ(sink.frames[0].payload, from_hex("10 20 02 A9 87"));
  ASSERT_EQ(sink.rejections.size(), 1U);
  EXPECT_EQ(sink.rejections[0].reason, XbusRejectReason::kBadChecksum);
  EXPECT_EQ(sink.rejections[0].stream_offset, 2U);
  EXPECT_EQ(parser.counters().rejected_for(XbusRejectReason::kBadChecksum), 1U);
  EXPECT_EQ(parser.counters().last_rejection.stream_offset, 2U);
  EXPECT_EQ(parser.counters().bytes_skipped, 2U + bad.size());
}

TEST(XbusFrameParser, FindsAValidFrameThatStartsInsideAFalseCandidate) {
  // A false preamble whose LEN swallows the real frame that follows: FA FF 36 20 claims 32 data bytes.
  std::vector<std::byte> stream = from_hex("FA FF 36 20 07");
  const auto good = make_xbus_frame(xbus_mid::kMtData2, from_hex("E0 20 04 01 80 00 07"));
  stream.insert(stream.end(), good.begin(), good.end());
  const auto filler = std::vector<std::byte>(40, std::byte{0x00});
  stream.insert(stream.end(), filler.begin(), filler.end());
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{5}, stream.size()}) {
    XbusParserCounters counters;
    const auto frames = parse_in_chunks(stream, chunk, &counters);
    ASSERT_EQ(frames.size(), 1U) << "chunk " << chunk;
    EXPECT_EQ(frames[0].stream_offset, 5U);
    EXPECT_EQ(frames[0].bytes, good);
    EXPECT_EQ(counters.rejected_for(XbusRejectReason::kBadChecksum), 1U);
  }
}

TEST(XbusFrameParser, FinishRecoversFramesHiddenBehindAnUnfinishedLongCandidate) {
  // FA FF 36 FF 08 00: an extended candidate of 2048 bytes that never completes; a real frame follows.
  std::vector<std::byte> stream = from_hex("FA FF 36 FF 08 00");
  const auto good = make_xbus_frame(xbus_mid::kGoToConfigAck);
  stream.insert(stream.end(), good.begin(), good.end());
  XbusFrameParser parser;
  FrameCollector sink;
  parser.feed(stream, sink);
  EXPECT_TRUE(sink.frames.empty());
  EXPECT_EQ(parser.buffered_bytes(), stream.size());
  parser.finish(sink);
  ASSERT_EQ(sink.frames.size(), 1U);
  EXPECT_EQ(sink.frames[0].stream_offset, 6U);
  ASSERT_EQ(sink.rejections.size(), 1U);
  EXPECT_EQ(sink.rejections[0].reason, XbusRejectReason::kTruncatedAtEnd);
  EXPECT_EQ(sink.rejections[0].stream_offset, 0U);
  EXPECT_EQ(parser.buffered_bytes(), 0U);
}

TEST(XbusFrameParser, RejectsAForeignBusIdAndAnExtendedLengthOutOfRange) {
  std::vector<std::byte> stream = from_hex("FA 01 36 00 C9");     // BID 0x01
  const auto ext_short = from_hex("FA FF 36 FF 00 10 00");        // extended length 16 < 255
  const auto ext_long = from_hex("FA FF 36 FF 08 01 00");         // extended length 2049 > 2048
  stream.insert(stream.end(), ext_short.begin(), ext_short.end());
  stream.insert(stream.end(), ext_long.begin(), ext_long.end());
  XbusParserCounters counters;
  EXPECT_TRUE(parse_in_chunks(stream, 2, &counters).empty());
  EXPECT_EQ(counters.rejected_for(XbusRejectReason::kBadBusId), 1U);
  EXPECT_EQ(counters.rejected_for(XbusRejectReason::kBadExtendedLength), 2U);
  EXPECT_EQ(counters.last_rejection.stream_offset, 12U);
  EXPECT_EQ(counters.bytes_skipped, stream.size());

  XbusFrameParser any({.accept_any_bus_id = true});
  FrameCollector sink;
  any.feed(from_hex("FA 01 36 00 C9"), sink);
  ASSERT_EQ(sink.frames.size(), 1U);
  EXPECT_EQ(sink.frames[0].bus_id, 0x01);
}

TEST(XbusFrameParser, MatchesTheReferenceParserOnRandomFramesGarbageAndChunking) {
  std::mt19937 rng(20190120);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::byte> stream;
  std::size_t valid_frames = 0;
  for (int k = 0; k < 400; ++k) {
    const int kind = byte(rng) % 6;
    if (kind <= 2) {  // valid frame, sometimes extended
      const std::size_t n = kind == 2 ? 255 + static_cast<std::size_t>(byte(rng)) * 3 : static_cast<std::size_t>(byte(rng)) % 255;
      std::vector<std::byte> payload(n);
      for (auto& b : payload) b = static_cast<std::byte>(byte(rng) % 4 == 0 ? 0xFA : byte(rng));
      const auto f = make_xbus_frame(static_cast<std::uint8_t>(byte(rng)), payload);
      stream.insert(stream.end(), f.begin(), f.end());
      ++valid_frames;
    } else if (kind == 3) {  // corrupted frame
      std::vector<std::byte> payload(static_cast<std::size_t>(byte(rng)) % 60);
      for (auto& b : payload) b = static_cast<std::byte>(byte(rng));
      auto f = make_xbus_frame(xbus_mid::kMtData2, payload);
      f[static_cast<std::size_t>(byte(rng)) % f.size()] ^= static_cast<std::byte>(1 + byte(rng) % 255);
      stream.insert(stream.end(), f.begin(), f.end());
    } else if (kind == 4) {  // false preamble fragments
      const auto f = from_hex("FA FF 36");
      stream.insert(stream.end(), f.begin(), f.end());
    } else {  // random garbage rich in 0xFA / 0xFF
      for (int g = byte(rng) % 20; g > 0; --g) {
        const int r = byte(rng) % 4;
        stream.push_back(static_cast<std::byte>(r == 0 ? 0xFA : r == 1 ? 0xFF : byte(rng)));
      }
    }
  }
  const auto expected = reference_parse(stream);
  EXPECT_GE(expected.size(), valid_frames * 9 / 10);  // the generator produced mostly decodable frames
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{64},
                                  std::size_t{1000}, stream.size()}) {
    EXPECT_EQ(parse_in_chunks(stream, chunk), expected) << "chunk size " << chunk;
  }
  // Random chunk boundaries.
  XbusFrameParser parser;
  FrameCollector sink;
  std::size_t i = 0;
  while (i < stream.size()) {
    const std::size_t n = std::min<std::size_t>(1 + static_cast<std::size_t>(byte(rng)) % 97, stream.size() - i);
    parser.feed(std::span<const std::byte>(stream).subspan(i, n), sink);
    i += n;
  }
  parser.finish(sink);
  EXPECT_EQ(sink.frames, expected);
}

class CountingSink final : public XbusFrameSink {
 public:
  void on_frame(const XbusFrame& f) override { bytes += f.payload.size(); ++frames; }
  std::size_t frames = 0, bytes = 0;
};

TEST(XbusFrameParser, DoesNotAllocateWhileParsingAfterConstruction) {
  std::vector<std::byte> stream;
  for (int k = 0; k < 200; ++k) {
    const auto f = make_xbus_frame(xbus_mid::kMtData2, std::vector<std::byte>(static_cast<std::size_t>(k * 7 % 600), std::byte{0x42}));
    stream.insert(stream.end(), f.begin(), f.end());
    stream.push_back(std::byte{0xFA});  // a false preamble after each frame
  }
  XbusFrameParser parser;
  CountingSink sink;
  const std::uint64_t before = g_allocations.load();
  for (std::size_t i = 0; i < stream.size(); i += 13) {
    parser.feed(std::span<const std::byte>(stream).subspan(i, std::min<std::size_t>(13, stream.size() - i)), sink);
  }
  parser.finish(sink);
  EXPECT_EQ(g_allocations.load() - before, 0U);
  EXPECT_EQ(sink.frames, 200U);
}

}  // namespace
}  // namespace cairn::drivers
