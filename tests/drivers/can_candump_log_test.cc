#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/can/candump_log.h"
#include "cairn/drivers/can/candump_log_source.h"
#include "cairn/drivers/can/candump_log_writer.h"

namespace cairn::drivers {
namespace {

CandumpRecord parse_frame_line(std::string_view line) {
  auto parsed = parse_candump_line(line, 1);
  EXPECT_TRUE(parsed.ok()) << (parsed.ok() ? "" : parsed.error().message);
  if (!parsed.ok()) return {};
  EXPECT_EQ(parsed->kind, CandumpLineKind::kFrame);
  return parsed->record;
}

std::string parse_error(std::string_view line, std::size_t line_number = 7) {
  auto parsed = parse_candump_line(line, line_number);
  EXPECT_FALSE(parsed.ok()) << "accepted: " << line;
  return parsed.ok() ? std::string() : parsed.error().message;
}

TEST(CandumpLine, ParsesTheProtocolsExampleTpdo) {
  const CandumpRecord r = parse_frame_line("(1700000000.123456) can0 185#E803000010270000");
  EXPECT_EQ(r.timestamp.ns(), 1700000000'123456000);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.frame.id, 0x185U);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.len, 8);
  EXPECT_EQ(r.frame.data[0], 0xE8);
  EXPECT_EQ(r.frame.data[5], 0x27);
  EXPECT_EQ(r.fraction_digits, 6);
}

TEST(CandumpLine, EightDigitIdIsExtended) {
  const CandumpRecord r = parse_frame_line("(1728458489.587321) can0 00D5A0C0#401FC0");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x00D5A0C0U);
  EXPECT_EQ(r.frame.len, 3);
  EXPECT_EQ(r.frame.wire_id(), 0x80D5A0C0U);
}

TEST(CandumpLine, RemoteRequestWithAndWithoutLength) {
  CandumpRecord r = parse_frame_line("(0000000001.000000) vcan0 123#R");
  EXPECT_TRUE(r.frame.rtr);
  EXPECT_EQ(r.frame.len, 0);
  r = parse_frame_line("(0000000001.000000) vcan0 123#R7");
  EXPECT_TRUE(r.frame.rtr);
  EXPECT_EQ(r.frame.len, 7);
  EXPECT_TRUE(r.frame.payload().empty());
}

TEST(CandumpLine, CanFdFlagsAndData) {
  const CandumpRecord r = parse_frame_line("(0000000001.000000) can0 123##1112233");
  EXPECT_TRUE(r.frame.fd);
  EXPECT_EQ(r.frame.fd_flags, kCanFdBrs);
  EXPECT_EQ(r.frame.len, 3);
  EXPECT_EQ(r.frame.data[2], 0x33);
  std::string twelve = "(0000000001.000000) can0 12345678##3";
  for (int i = 0; i < 12; ++i) twelve += "AB";
  const CandumpRecord fd12 = parse_frame_line(twelve);
  EXPECT_TRUE(fd12.frame.extended);
  EXPECT_EQ(fd12.frame.len, 12);
  EXPECT_EQ(fd12.frame.fd_flags, kCanFdBrs | kCanFdEsi);
}

TEST(CandumpLine, ErrorFrameIsNotExtended) {
  const CandumpRecord r = parse_frame_line("(0000000001.000000) can0 20000080#0000000000000000");
  EXPECT_TRUE(r.frame.error);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x80U);  // CAN_ERR_BUSERROR
  EXPECT_EQ(r.frame.wire_id(), 0x20000080U);
}

TEST(CandumpLine, RawDlcSuffixNanosecondsDirectionAndAlignment) {
  CandumpRecord r = parse_frame_line("(0000000001.000000) can0 123#1122334455667788_E");
  EXPECT_EQ(r.frame.raw_dlc, 0xE);
  r = parse_frame_line("(1700000000.123456789)  can0 7FF#01 R\r");
  EXPECT_EQ(r.timestamp.ns(), 1700000000'123456789);
  EXPECT_EQ(r.fraction_digits, 9);
  EXPECT_EQ(r.interface, "can0");
  EXPECT_EQ(r.direction, 'R');
  r = parse_frame_line("(1.000000) can0 123#de.ad.be.ef");
  EXPECT_EQ(r.frame.len, 4);
  EXPECT_EQ(r.frame.data[3], 0xEF);
}

TEST(CandumpLine, BlankAndDropcountLines) {
  auto blank = parse_candump_line("   ", 1);
  ASSERT_TRUE(blank.ok());
  EXPECT_EQ(blank->kind, CandumpLineKind::kBlank);
  auto drop = parse_candump_line("DROPCOUNT: dropped 12 CAN frames on 'can0' socket (total drops 40)", 2);
  ASSERT_TRUE(drop.ok());
  EXPECT_EQ(drop->kind, CandumpLineKind::kDropCount);
  EXPECT_EQ(drop->dropped_frames, 12U);
}

TEST(CandumpLine, ErrorsNameLineAndColumn) {
  EXPECT_NE(parse_error("1700000000.123456 can0 185#00").find("line 7, column 1: missing timestamp"), std::string::npos);
  const std::string digits = parse_error("(1700000000.1234) can0 185#00");
  EXPECT_NE(digits.find("line 7"), std::string::npos) << digits;
  EXPECT_NE(digits.find("6 (µs) or 9 (ns)"), std::string::npos) << digits;
  EXPECT_NE(parse_error("(1.000000) can0 1850#00").find("4 hex digits"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 800#00").find("above 0x7FF"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 123#112233445566778899").find("more than 8 data bytes"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 123#1").find("bad data byte"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 123##1112233445566778899").find("CAN FD frame with 9"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 123#11_E").find("raw DLC"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 123#11 X").find("trailing text"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0").find("missing frame"), std::string::npos);
  EXPECT_NE(parse_error("(1.000000) can0 C0000001#00").find("above 29 bits"), std::string::npos);
  const std::string column = parse_error("(1.000000) can0 123#11G2", 42);
  EXPECT_NE(column.find("line 42, column 23"), std::string::npos) << column;
}

TEST(CandumpWriter, FormatsLikeCandump) {
  CandumpRecord record;
  record.timestamp = Time::from_ns(5'000'123'000);
  record.interface = "can0";
  record.frame.id = 0x185;
  record.frame.len = 2;
  record.frame.data[0] = 0xE8;
  record.frame.data[1] = 0x03;
  std::string out;
  ASSERT_TRUE(append_candump_line(record, out).ok());
  EXPECT_EQ(out, "(0000000005.000123) can0 185#E803\n");
  out.clear();
  record.frame.extended = true;
  record.frame.id = 0xD540A0;
  record.frame.len = 0;
  ASSERT_TRUE(append_candump_line(record, out, 6).ok());
  EXPECT_EQ(out, "(0000000005.000123)   can0 00D540A0#\n");
  out.clear();
  record.frame.id = 0x1FFFFFFF + 1U;
  EXPECT_FALSE(append_candump_line(record, out).ok());
  EXPECT_TRUE(out.empty());
}

// Every frame kind, written and read back: the reader must return exactly what the writer was given.
TEST(CandumpWriter, RoundTripsThroughTheLogSource) {
  std::vector<CanFrame> frames;
  CanFrame f;
  f.id = 0x185; f.len = 8; for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(i * 37);
  frames.push_back(f);
  f = {}; f.id = 0x00D540A0; f.extended = true; f.len = 3; f.data = {0x40, 0x1F, 0xC0};
  frames.push_back(f);
  f = {}; f.id = 0x123; f.rtr = true; f.len = 5;
  frames.push_back(f);
  f = {}; f.id = 0x123; f.len = 8; f.raw_dlc = 0xF;
  frames.push_back(f);
  f = {}; f.id = 0x1ABCDEF0; f.extended = true; f.fd = true; f.fd_flags = kCanFdBrs; f.len = 64;
  for (int i = 0; i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(255 - i);
  frames.push_back(f);
  f = {}; f.id = 0x004 | 0x200; f.error = true; f.len = 8; f.data[1] = 0x04; f.data[6] = 97;
  frames.push_back(f);
  f = {}; f.id = 0x080; f.len = 0;  // SYNC
  frames.push_back(f);

  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("cairn_can_roundtrip_" + std::to_string(::getpid()) + ".log");
  for (const std::uint8_t digits : {std::uint8_t{6}, std::uint8_t{9}}) {
    {
      auto writer = CandumpLogWriter::create(path, {digits, 0});
      ASSERT_TRUE(writer.ok());
      for (std::size_t i = 0; i < frames.size(); ++i) {
        std::array<std::byte, 72> wire{};
        auto size = encode_wire_frame(frames[i], wire);
        ASSERT_TRUE(size.ok()) << size.error().message;
        auto ok = (*writer)->write(Time::from_ns(1700000000'000000000 + static_cast<std::int64_t>(i) * 1'234'567'891),
                                   i % 2 ? "vcan1" : "can0", std::span<const std::byte>(wire.data(), *size));
        ASSERT_TRUE(ok.ok()) << ok.error().message;
      }
      ASSERT_TRUE((*writer)->flush().ok());
    }
    auto source = CandumpLogSource::open(path);
    ASSERT_TRUE(source.ok());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      auto next = (*source)->next();
      ASSERT_TRUE(next.ok()) << next.error().message;
      ASSERT_TRUE(next->has_value());
      const CandumpLogFrame& got = **next;
      EXPECT_EQ(got.frame, frames[i]) << "frame " << i;
      EXPECT_EQ(got.interface, i % 2 ? "vcan1" : "can0");
      const std::int64_t ns = 1700000000'000000000 + static_cast<std::int64_t>(i) * 1'234'567'891;
      EXPECT_EQ(got.log_time.ns(), digits == 9 ? ns : ns / 1000 * 1000);
      EXPECT_EQ(got.wire.size(), frames[i].fd ? 72U : 16U);
      auto decoded = decode_wire_frame(got.wire);
      ASSERT_TRUE(decoded.ok());
      EXPECT_EQ(*decoded, frames[i]);
    }
    auto end = (*source)->next();
    ASSERT_TRUE(end.ok());
    EXPECT_FALSE(end->has_value());
    EXPECT_EQ((*source)->stats().frames, frames.size());
    EXPECT_EQ((*source)->stats().fd_frames, 1U);
    EXPECT_EQ((*source)->stats().error_frames, 1U);
    EXPECT_EQ((*source)->stats().rtr_frames, 1U);
  }
  std::filesystem::remove(path);
}

TEST(CandumpLogSource, MalformedLineIsReportedWithItsNumberAndSkipped) {
  auto source = CandumpLogSource::from_string(
      "(1.000000) can0 123#11\n\nDROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)\n"
      "(2.000000) can0 12#11\n(3.000000) can0 124#22\n");
  auto first = source->next();
  ASSERT_TRUE(first.ok() && first->has_value());
  auto bad = source->next();
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("line 4,"), std::string::npos) << bad.error().message;
  auto third = source->next();
  ASSERT_TRUE(third.ok() && third->has_value());
  EXPECT_EQ((*third)->frame.id, 0x124U);
  EXPECT_EQ((*third)->line_number, 5U);
  EXPECT_EQ(source->stats().malformed_lines, 1U);
  EXPECT_EQ(source->stats().blank_lines, 1U);
  EXPECT_EQ(source->stats().dropped_frames, 3U);
}

struct RealLogExpectation {
  const char* file;
  std::uint64_t frames;
  std::map<std::uint32_t, std::uint64_t> per_id;  // empty: only the total is known from SOURCE.md
  double min_duration_s;
  double max_duration_s;
};

// The counts per id and the durations are the ones SOURCE.md lists (counted there with text tools).
TEST(CandumpLogSource, RealTetraAeroLogsParseCompletely) {
  const std::filesystem::path dir = std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "candump-tetra-aero-drone";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "missing " << dir;
  const std::vector<RealLogExpectation> logs = {
      {"candump-2024-10-09_162129.log", 22464, {{0x00D540A0, 18719}, {0x00D5A0C0, 3745}}, 79.85, 79.95},
      {"candump-2024-10-11_160637.log", 16043, {{0x00D540A0, 13380}, {0x00D5A0C0, 2663}}, 53.95, 54.05},
      // SOURCE.md says 151 / 152 (wc -l); these two files end without a final '\n', so the last
      // line is a 152nd / 153rd frame (grep -c '' agrees).
      {"candump-2022-02-22_161128_test03-04-2.log", 152, {}, 0.0, 0.40},
      {"candump-2022-02-22_161128_test03-04-5.log", 153, {}, 0.0, 0.40},
  };
  for (const RealLogExpectation& expected : logs) {
    SCOPED_TRACE(expected.file);
    auto source = CandumpLogSource::open(dir / expected.file);
    ASSERT_TRUE(source.ok()) << source.error().message;
    std::map<std::uint32_t, std::uint64_t> per_id;
    std::int64_t first_ns = 0;
    std::int64_t min_ns = INT64_MAX;
    std::int64_t max_ns = INT64_MIN;
    std::uint64_t frames = 0;
    while (true) {
      auto next = (*source)->next();
      ASSERT_TRUE(next.ok()) << next.error().message;
      if (!next->has_value()) break;
      const CandumpLogFrame& frame = **next;
      EXPECT_TRUE(frame.frame.extended) << "line " << frame.line_number;
      EXPECT_EQ(frame.interface, "can0");
      EXPECT_EQ(frame.wire.size(), 16U);
      if (frames == 0) first_ns = frame.log_time.ns();
      min_ns = std::min(min_ns, frame.log_time.ns());
      max_ns = std::max(max_ns, frame.log_time.ns());
      ++per_id[frame.frame.id];
      ++frames;
    }
    EXPECT_EQ(frames, expected.frames);
    EXPECT_EQ((*source)->stats().lines, expected.frames) << "every line must be a frame";
    EXPECT_EQ((*source)->stats().malformed_lines, 0U);
    EXPECT_EQ((*source)->stats().extended_frames, expected.frames);
    if (!expected.per_id.empty()) {
      EXPECT_EQ(per_id, expected.per_id);
    }
    const double duration_s = static_cast<double>(max_ns - min_ns) * 1e-9;
    EXPECT_GE(duration_s, expected.min_duration_s);
    EXPECT_LE(duration_s, expected.max_duration_s);
    EXPECT_GT(first_ns, 1'600'000'000'000'000'000) << "Unix wall-clock timestamps (2020s)";
  }
}

TEST(CandumpLogSource, RealLogFirstLinesDecodeToTheirBytes) {
  const std::filesystem::path path =
      std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "candump-tetra-aero-drone" / "candump-2024-10-09_162129.log";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  auto source = CandumpLogSource::open(path);
  ASSERT_TRUE(source.ok());
  auto first = (*source)->next();
  ASSERT_TRUE(first.ok() && first->has_value());
  // "(1728458489.567252) can0 00D540A0#0000000000F7FF20"
  EXPECT_EQ((*first)->log_time.ns(), 1728458489'567252000);
  const std::array<std::uint8_t, 8> expected = {0x00, 0x00, 0x00, 0x00, 0x00, 0xF7, 0xFF, 0x20};
  ASSERT_EQ((*first)->frame.len, 8);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ((*first)->frame.data[i], expected[i]) << i;
  // Wire bytes as struct can_frame: can_id = 0x80D540A0 (EFF) in host order, len 8, data at offset 8.
  const std::span<const std::byte> wire = (*first)->wire;
  EXPECT_EQ(std::to_integer<unsigned>(wire[0]), 0xA0U);
  EXPECT_EQ(std::to_integer<unsigned>(wire[3]), 0x80U);
  EXPECT_EQ(std::to_integer<unsigned>(wire[4]), 8U);
  EXPECT_EQ(std::to_integer<unsigned>(wire[13]), 0xF7U);
}

}  // namespace
}  // namespace cairn::drivers
