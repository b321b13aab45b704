// TiMmwaveStreamParser on synthetic UART streams: chunking, garbage, truncated frames, corrupt
// lengths, timing. Frames come from the encoder (itself checked byte for byte against a hand-built
// frame in radar_ti_mmwave_frame_test); the parser's output is compared with decoding each frame on
// its own (the obvious slow path).

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"
#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"

namespace cairn::drivers {
namespace {

std::vector<std::byte> make_frame(std::uint32_t number, std::size_t points, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-10.0F, 10.0F);
  TiMmwaveFrameContent c;
  c.frame_number = number;
  for (std::size_t i = 0; i < points; ++i) {
    RadarDetection d;
    d.position_m = {u(rng), u(rng) + 10.0F, u(rng) * 0.2F};
    d.doppler_m_s = u(rng) * 0.1F;
    d.snr_db = std::round(u(rng) * 10.0F + 150.0F) / 10.0F;
    d.noise_db = std::round(u(rng) * 10.0F) / 10.0F;
    c.detections.push_back(d);
  }
  c.range_profile.assign(64, static_cast<std::uint16_t>(number));
  std::vector<std::byte> out;
  encode_ti_mmwave_frame(c, out);
  return out;
}

struct Collected {
  std::vector<std::uint32_t> numbers;
  std::vector<std::vector<RadarDetection>> detections;
  std::vector<Time> times;
};

void drain(TiMmwaveStreamParser& p, Collected& c) {
  while (const TiMmwaveFrame* f = p.next()) {
    c.numbers.push_back(f->header.frame_number);
    c.detections.push_back(f->detections.detections);
    c.times.push_back(f->detections.receive_time);
  }
}

void expect_same(const std::vector<RadarDetection>& a, const std::vector<RadarDetection>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position_m, b[i].position_m);
    EXPECT_EQ(a[i].doppler_m_s, b[i].doppler_m_s);
    EXPECT_EQ(a[i].snr_db, b[i].snr_db);
    EXPECT_EQ(a[i].noise_db, b[i].noise_db);
  }
}

TEST(TiMmwaveStreamParser, ReassemblesFramesSplitAcrossChunksOfEverySize) {
  std::mt19937 rng(7);
  std::vector<std::vector<std::byte>> frames;
  std::vector<std::byte> stream;
  for (std::uint32_t i = 0; i < 6; ++i) {
    frames.push_back(make_frame(100 + i, 3 + 7 * i, rng));
    stream.insert(stream.end(), frames.back().begin(), frames.back().end());
  }
  for (std::size_t chunk = 1; chunk <= 97; chunk += 3) {
    TiMmwaveStreamParser parser(TiMmwaveStreamOptions{{}, 0});
    Collected got;
    for (std::size_t off = 0; off < stream.size(); off += chunk) {
      const std::size_t n = std::min(chunk, stream.size() - off);
      parser.push(std::span<const std::byte>(stream.data() + off, n), Time::from_ns(static_cast<std::int64_t>(off)));
      drain(parser, got);
    }
    ASSERT_EQ(got.numbers.size(), frames.size()) << "chunk " << chunk;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      TiMmwaveFrame direct;
      ASSERT_EQ(decode_ti_mmwave_frame(frames[i], Time(), direct), TiMmwaveFrameStatus::kOk);
      EXPECT_EQ(got.numbers[i], 100 + i);
      expect_same(got.detections[i], direct.detections.detections);
    }
    EXPECT_EQ(parser.counters().garbage_bytes, 0U);
    EXPECT_EQ(parser.counters().total_rejected(), 0U);
    EXPECT_EQ(parser.counters().frame_number_gaps, 0U);
  }
}

TEST(TiMmwaveStreamParser, CountsGarbageBetweenFramesAndKeepsAllFrames) {
  std::mt19937 rng(11);
  std::vector<std::byte> stream;
  std::size_t garbage = 0;
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::uint32_t i = 0; i < 20; ++i) {
    const std::size_t g = static_cast<std::size_t>(byte(rng)) % 50;
    for (std::size_t k = 0; k < g; ++k) stream.push_back(static_cast<std::byte>(byte(rng) & 0xF0));  // never 0x02
    garbage += g;
    const auto f = make_frame(i, 10, rng);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  TiMmwaveStreamParser parser;
  Collected got;
  parser.push(stream, Time::from_ns(0));
  drain(parser, got);
  EXPECT_EQ(got.numbers.size(), 20U);
  EXPECT_EQ(parser.counters().garbage_bytes, garbage);
  EXPECT_EQ(parser.counters().frames, 20U);
}

TEST(TiMmwaveStreamParser, DropsTruncatedFrameAndResumesAtTheNextMagicWord) {
  std::mt19937 rng(3);
  const auto f1 = make_frame(1, 20, rng);
  auto f2 = make_frame(2, 20, rng);
  const auto f3 = make_frame(3, 20, rng);
  std::vector<std::byte> stream(f1);
  stream.insert(stream.end(), f2.begin(), f2.begin() + 100);  // UART lost the rest of frame 2
  stream.insert(stream.end(), f3.begin(), f3.end());
  TiMmwaveStreamParser parser;
  Collected got;
  for (std::size_t off = 0; off < stream.size(); off += 64) {
    parser.push(std::span<const std::byte>(stream.data() + off, std::min<std::size_t>(64, stream.size() - off)), Time());
    drain(parser, got);
  }
  EXPECT_EQ(got.numbers, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(parser.counters().truncated_frames, 1U);
  EXPECT_EQ(parser.counters().garbage_bytes, 100U);
  EXPECT_EQ(parser.counters().frame_number_gaps, 1U);
  EXPECT_EQ(parser.counters().missed_frames, 1U);
}

TEST(TiMmwaveStreamParser, RejectsCorruptLengthsAndResynchronises) {
  std::mt19937 rng(5);
  auto bad_len = make_frame(1, 5, rng);
  bad_len[12] = std::byte{0xFF};
  bad_len[13] = std::byte{0xFF};
  bad_len[14] = std::byte{0xFF};  // totalPacketLen ≈ 16 MiB
  auto bad_tlv = make_frame(2, 5, rng);
  bad_tlv[28] = std::byte{4};  // numDetectedObj 4 vs TLV 1 with 5 points
  const auto good = make_frame(3, 5, rng);
  std::vector<std::byte> stream(bad_len);
  stream.insert(stream.end(), bad_tlv.begin(), bad_tlv.end());
  stream.insert(stream.end(), good.begin(), good.end());
  TiMmwaveStreamParser parser;
  Collected got;
  parser.push(stream, Time());
  drain(parser, got);
  EXPECT_EQ(got.numbers, (std::vector<std::uint32_t>{3}));
  const auto& c = parser.counters();
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(TiMmwaveFrameStatus::kBadTotalLength)], 1U);
  EXPECT_EQ(c.rejected[static_cast<std::size_t>(TiMmwaveFrameStatus::kBadTlvLength)], 1U);
  EXPECT_EQ(c.garbage_bytes, bad_len.size() + bad_tlv.size());
}

TEST(TiMmwaveStreamParser, RandomBytesNeverYieldFramesAndKeepTheBufferBounded) {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  TiMmwaveStreamParser parser;
  std::vector<std::byte> chunk(4096);
  std::size_t frames = 0;
  for (int round = 0; round < 256; ++round) {
    for (auto& b : chunk) b = static_cast<std::byte>(byte(rng));
    parser.push(chunk, Time());
    while (parser.next() != nullptr) ++frames;
    EXPECT_LE(parser.buffered_bytes(), 7U);
  }
  EXPECT_EQ(frames, 0U);
  EXPECT_EQ(parser.counters().garbage_bytes + parser.buffered_bytes(), 256U * 4096);
}

TEST(TiMmwaveStreamParser, StampsFrameStartFromTheCompletingChunkAndBaudRate) {
  std::mt19937 rng(1);
  const auto f = make_frame(9, 30, rng);  // 40 + 8 + 480 + 8 + 120 + 8 + 128 → padded
  TiMmwaveStreamParser parser(TiMmwaveStreamOptions{{}, 921600});
  const std::size_t split = 200;
  parser.push(std::span<const std::byte>(f.data(), split), Time::from_ns(1'000'000'000));
  EXPECT_EQ(parser.next(), nullptr);
  // The second chunk carries the rest of the frame plus 10 bytes of the next one.
  std::vector<std::byte> rest(f.begin() + split, f.end());
  for (int i = 0; i < 10; ++i) rest.push_back(std::byte{0x00});
  const Time t2 = Time::from_ns(1'010'000'000);
  parser.push(rest, t2);
  const TiMmwaveFrame* frame = parser.next();
  ASSERT_NE(frame, nullptr);
  const auto bytes_since_start = static_cast<std::int64_t>(f.size() + 10);
  EXPECT_EQ(frame->detections.receive_time, t2 - Duration::nanoseconds(bytes_since_start * 10 * 1'000'000'000LL / 921600));
}

}  // namespace
}  // namespace cairn::drivers
