// McapReader: summary and index use, robustness to truncated, corrupt and hand-made files.

#include "cairn/core/mcap_reader.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/crc32.h"
#include "cairn/core/mcap_writer.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_mcap_reader_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::byte> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto b = std::as_bytes(std::span<const char>(chars));
  return {b.begin(), b.end()};
}

struct Msg {
  std::uint16_t channel;
  std::uint32_t sequence;
  Time log_time;
  std::vector<std::byte> data;
  bool operator==(const Msg&) const = default;
};

using Visitor = std::function<bool(const McapMessageView&)>;

Visitor collect(std::vector<Msg>& out) {
  return [&out](const McapMessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, {m.data.begin(), m.data.end()}});
    return true;
  };
}

// A recording with three channels, shuffled (non-monotonic) log times and many small chunks.
fs::path write_recording(const std::string& name, McapCompression compression, std::vector<Msg>* written = nullptr,
                         int count = 600, std::uint64_t chunk_size = 4096) {
  const fs::path path = temp_file(name);
  McapWriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = chunk_size;
  options.chunk_max_duration = Duration::seconds(60.0);
  McapWriter writer(path, options);
  const auto schema_data = std::as_bytes(std::span<const char>("schema", 6));
  const auto schema = writer.add_schema("s", "raw", schema_data);
  std::uint16_t ids[3];
  ids[0] = writer.add_channel("/a", "raw", schema);
  ids[1] = writer.add_channel("/b", "raw", schema);
  ids[2] = writer.add_channel("/c", "raw", 0);
  writer.add_metadata("info", {{"k", "v"}});
  std::mt19937 rng(1234);
  std::uint32_t seq[3] = {0, 0, 0};
  for (int i = 0; i < count; ++i) {
    const int k = static_cast<int>(rng() % 3);
    // Time mostly increases but jumps back by up to 50 ms, and repeats values (ties) now and then.
    const std::int64_t t = 1'000'000'000LL + i * 1'000'000LL - static_cast<std::int64_t>(rng() % 50) * 1'000'000LL;
    std::vector<std::byte> data(20 + rng() % 200);
    for (auto& b : data) b = static_cast<std::byte>(rng() % 16);
    EXPECT_TRUE(writer.write(ids[k], Time::from_ns(t), Time::from_ns(t + 5), data));
    if (written != nullptr) written->push_back({ids[k], seq[k]++, Time::from_ns(t), data});
  }
  writer.close();
  return path;
}

TEST(McapReader, IndexedReadVisitsMessagesSortedByLogTimeWithTiesInFileOrder) {
  for (McapCompression c : {McapCompression::kNone, McapCompression::kZstd, McapCompression::kLz4}) {
    std::vector<Msg> written;
    const fs::path path = write_recording("indexed.mcap", c, &written);
    McapReader reader(path);
    ASSERT_TRUE(reader.has_summary()) << reader.summary_error();
    ASSERT_GT(reader.chunk_indexes().size(), 10u);
    std::vector<Msg> got;
    const McapReadResult r = reader.read_messages_indexed(collect(got));
    EXPECT_TRUE(r.complete) << r.error;
    EXPECT_EQ(r.chunks, reader.chunk_indexes().size());
    std::vector<Msg> expected = written;
    std::stable_sort(expected.begin(), expected.end(), [](const Msg& a, const Msg& b) { return a.log_time < b.log_time; });
    ASSERT_EQ(got.size(), expected.size());
    EXPECT_TRUE(got == expected);
    EXPECT_FALSE(std::is_sorted(written.begin(), written.end(),
                                [](const Msg& a, const Msg& b) { return a.log_time < b.log_time; }))
        << "the test recording should be out of order";
  }
}

TEST(McapReader, LinearReadVisitsMessagesInFileOrder) {
  std::vector<Msg> written;
  const fs::path path = write_recording("linear.mcap", McapCompression::kZstd, &written);
  McapReader reader(path);
  std::vector<Msg> got;
  const McapReadResult r = reader.read_messages(collect(got));
  EXPECT_TRUE(r.complete) << r.error;
  EXPECT_EQ(r.messages, written.size());
  EXPECT_TRUE(got == written);
  EXPECT_LT(r.valid_end_offset, reader.size_bytes()) << "DataEnd ends before the summary";
}

TEST(McapReader, VisitorCanStopTheIteration) {
  const fs::path path = write_recording("stop.mcap", McapCompression::kLz4);
  McapReader reader(path);
  int seen = 0;
  const McapReadResult r = reader.read_messages([&](const McapMessageView&) { return ++seen < 5; });
  EXPECT_TRUE(r.stopped_by_visitor);
  EXPECT_EQ(seen, 5);
  seen = 0;
  const McapReadResult ri = reader.read_messages_indexed([&](const McapMessageView&) { return ++seen < 7; });
  EXPECT_TRUE(ri.stopped_by_visitor);
  EXPECT_EQ(seen, 7);
}

TEST(McapReader, TruncatedFileAtAnyLengthYieldsAPrefixOfTheMessages) {
  for (McapCompression c : {McapCompression::kNone, McapCompression::kZstd, McapCompression::kLz4}) {
    std::vector<Msg> written;
    const fs::path path = write_recording("truncate.mcap", c, &written, 300, 2048);
    const std::vector<std::byte> full = read_file(path);
    // magic, Header record prefix, profile "cairn" and library "cairn" strings.
    const std::uint64_t header_end = 8 + 9 + (4 + 5) + (4 + 5);
    std::size_t previous_count = 0;
    for (std::size_t cut = 0; cut < full.size(); cut += 37) {
      const std::span<const std::byte> prefix(full.data(), cut);
      std::optional<McapReader> reader;
      try {
        reader.emplace(prefix);
      } catch (const std::runtime_error&) {
        EXPECT_LT(cut, 64u) << "only a cut inside magic/header may be rejected";
        continue;
      }
      std::vector<Msg> got;
      const McapReadResult r = reader->read_messages(collect(got));
      ASSERT_LE(got.size(), written.size());
      EXPECT_TRUE(std::equal(got.begin(), got.end(), written.begin())) << "cut " << cut;
      EXPECT_GE(got.size(), previous_count) << "more bytes never give fewer messages";
      previous_count = got.size();
      EXPECT_LE(r.valid_end_offset, cut);
      EXPECT_GE(r.valid_end_offset, header_end);
      if (!r.complete) {
        EXPECT_TRUE(r.truncated) << "cut " << cut << ": " << r.error;
        EXPECT_FALSE(reader->has_summary());
        EXPECT_FALSE(r.crc_mismatch);
        // Channels are recovered from the data section when there is no summary.
        for (const Msg& m : got) EXPECT_NE(reader->channel(m.channel), nullptr);
        const McapReadResult ri = reader->read_messages_indexed([](const McapMessageView&) { return true; });
        EXPECT_FALSE(ri.error.empty());
      }
    }
    EXPECT_EQ(previous_count, written.size()) << "a cut inside the summary keeps every message";
  }
}

TEST(McapReader, CorruptChunkFailsItsCrc) {
  const fs::path path = write_recording("corrupt.mcap", McapCompression::kNone);
  std::vector<std::byte> bytes = read_file(path);
  std::uint64_t second_chunk = 0;
  std::uint64_t messages_in_first = 0;
  {
    McapReader reader{std::span<const std::byte>(bytes)};
    ASSERT_GE(reader.chunk_indexes().size(), 2u);
    second_chunk = reader.chunk_indexes()[1].chunk_start_offset;
    // Each Message Index record: opcode, length u64, channel u16, then the entries' byte length u32.
    for (const auto& [channel, offset] : reader.chunk_indexes()[0].message_index_offsets) {
      (void)channel;
      std::uint32_t array_bytes = 0;
      for (int i = 0; i < 4; ++i) array_bytes |= static_cast<std::uint32_t>(bytes[offset + 11 + i]) << (8 * i);
      messages_in_first += array_bytes / 16;
    }
    ASSERT_GT(messages_in_first, 0u);
  }
  // Flip one payload byte in the middle of the second chunk (uncompressed, so only the CRC can tell).
  bytes[second_chunk + 200] ^= std::byte{0x01};
  McapReader reader{std::span<const std::byte>(bytes)};
  std::vector<Msg> got;
  const McapReadResult r = reader.read_messages(collect(got));
  EXPECT_TRUE(r.crc_mismatch);
  EXPECT_FALSE(r.complete);
  EXPECT_FALSE(r.truncated);
  EXPECT_NE(r.error.find("CRC"), std::string::npos) << r.error;
  EXPECT_EQ(r.valid_end_offset, second_chunk);
  EXPECT_EQ(got.size(), messages_in_first);

  // The summary is intact, so the index is used, and it hits the same chunk.
  ASSERT_TRUE(reader.has_summary());
  const McapReadResult ri = reader.read_messages_indexed([](const McapMessageView&) { return true; });
  EXPECT_TRUE(ri.crc_mismatch);
  EXPECT_FALSE(ri.complete);

  McapReaderOptions no_crc;
  no_crc.verify_crcs = false;
  McapReader lenient{std::span<const std::byte>(bytes), no_crc};
  const McapReadResult rl = lenient.read_messages([](const McapMessageView&) { return true; });
  EXPECT_FALSE(rl.crc_mismatch);
}

TEST(McapReader, CorruptSummaryFallsBackToScanningTheDataSection) {
  const fs::path path = write_recording("bad_summary.mcap", McapCompression::kZstd);
  std::vector<std::byte> bytes = read_file(path);
  std::uint64_t summary_start = 0;
  {
    McapReader reader{std::span<const std::byte>(bytes)};
    ASSERT_TRUE(reader.has_summary());
    ASSERT_FALSE(reader.chunk_indexes().empty());
    // Footer: opcode, length, then summary_start u64.
    const std::size_t footer = bytes.size() - 8 - 29;
    for (int i = 0; i < 8; ++i) summary_start |= static_cast<std::uint64_t>(bytes[footer + 9 + i]) << (8 * i);
  }
  bytes[summary_start + 12] ^= std::byte{0xFF};
  McapReader reader{std::span<const std::byte>(bytes)};
  EXPECT_FALSE(reader.has_summary());
  EXPECT_EQ(reader.summary_error(), "summary CRC mismatch");
  EXPECT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.schemas().size(), 1u);
  ASSERT_EQ(reader.metadata().size(), 1u);
  const McapReadResult r = reader.read_messages([](const McapMessageView&) { return true; });
  EXPECT_TRUE(r.complete) << r.error;
  EXPECT_EQ(r.messages, 600u);
}

TEST(McapReader, DetectsACorruptDataSectionCrc) {
  const fs::path path = write_recording("bad_data_crc.mcap", McapCompression::kZstd);
  std::vector<std::byte> bytes = read_file(path);
  // The Header's library string is covered only by the data-section CRC.
  const auto it = std::search(bytes.begin(), bytes.end(), std::begin("cairn") , std::begin("cairn") + 5,
                              [](std::byte b, char ch) { return b == static_cast<std::byte>(ch); });
  ASSERT_NE(it, bytes.end());
  *it = static_cast<std::byte>('C');
  McapReader reader{std::span<const std::byte>(bytes)};
  const McapReadResult r = reader.read_messages([](const McapMessageView&) { return true; });
  EXPECT_TRUE(r.crc_mismatch);
  EXPECT_EQ(r.error, "data section CRC mismatch");
}

TEST(McapReader, RejectsFilesWithoutMagicOrHeaderNamingThePath) {
  const fs::path empty = temp_file("zero.mcap");
  { std::ofstream(empty, std::ios::binary); }
  try {
    McapReader reader(empty);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(empty.string()), std::string::npos) << e.what();
  }
  const fs::path text = temp_file("text.mcap");
  { std::ofstream(text, std::ios::binary) << "this is not an mcap file at all"; }
  EXPECT_THROW(McapReader{text}, std::runtime_error);
  EXPECT_THROW(McapReader{temp_file("missing.mcap")}, std::runtime_error);
  // Magic followed by something that is not a Header record.
  std::vector<std::byte> bad(kMcapMagic.begin(), kMcapMagic.end());
  bad.insert(bad.end(), {std::byte{0x05}, std::byte{0}, std::byte{0}, std::byte{0}, std::byte{0}, std::byte{0},
                         std::byte{0}, std::byte{0}, std::byte{0}});
  EXPECT_THROW(McapReader{std::span<const std::byte>(bad)}, std::runtime_error);
}

// Hand-assembled file: messages outside any chunk, channel records without a summary, unknown opcode.
class RecordBuilder {
 public:
  RecordBuilder() { bytes_.assign(kMcapMagic.begin(), kMcapMagic.end()); }
  RecordBuilder& begin(std::uint8_t op) {
    bytes_.push_back(static_cast<std::byte>(op));
    length_at_ = bytes_.size();
    u64(0);
    return *this;
  }
  RecordBuilder& end() {
    const std::uint64_t len = bytes_.size() - length_at_ - 8;
    for (int i = 0; i < 8; ++i) bytes_[length_at_ + i] = static_cast<std::byte>(len >> (8 * i));
    return *this;
  }
  RecordBuilder& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<std::byte>(v >> (8 * i)));
    return *this;
  }
  RecordBuilder& u16(std::uint16_t v) { return le(v, 2); }
  RecordBuilder& u32(std::uint32_t v) { return le(v, 4); }
  RecordBuilder& u64(std::uint64_t v) { return le(v, 8); }
  RecordBuilder& str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    for (char ch : s) bytes_.push_back(static_cast<std::byte>(ch));
    return *this;
  }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
  std::size_t length_at_ = 0;
};

TEST(McapReader, ReadsMessagesOutsideChunksAndSkipsUnknownRecords) {
  RecordBuilder b;
  b.begin(0x01).str("ros2").str("handmade").end();
  b.begin(0x04).u16(7).u16(0).str("/loose").str("json").u32(0).end();
  b.begin(0x05).u16(7).u32(41).u64(100).u64(99).str("").end();  // payload = 4 zero bytes (empty string len)
  b.begin(0x80).u64(123456).end();                                // unknown opcode: skipped
  b.begin(0x05).u16(7).u32(42).u64(50).u64(49).u32(0xDEADBEEF).end();
  b.begin(0x0F).u32(0).end();
  b.begin(0x02).u64(0).u64(0).u32(0).end();
  b.bytes().insert(b.bytes().end(), kMcapMagic.begin(), kMcapMagic.end());

  McapReader reader{std::span<const std::byte>(b.bytes())};
  EXPECT_EQ(reader.profile(), "ros2");
  EXPECT_EQ(reader.library(), "handmade");
  EXPECT_FALSE(reader.has_summary());
  EXPECT_TRUE(reader.summary_error().empty()) << reader.summary_error();
  ASSERT_NE(reader.channel(7), nullptr);
  EXPECT_EQ(reader.channel(7)->topic, "/loose");
  std::vector<Msg> got;
  const McapReadResult r = reader.read_messages(collect(got));
  EXPECT_TRUE(r.complete) << r.error;
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].sequence, 41u);
  EXPECT_EQ(got[0].log_time, Time::from_ns(100));
  EXPECT_EQ(got[0].data.size(), 4u);
  EXPECT_EQ(got[1].sequence, 42u);
  EXPECT_EQ(got[1].data.size(), 4u);
  EXPECT_EQ(r.chunks, 0u);
}

TEST(McapReader, RejectsChunksClaimingHugeSizesWithoutAllocating) {
  RecordBuilder b;
  b.begin(0x01).str("").str("").end();
  // zstd chunk claiming 1 TiB uncompressed from 8 bytes.
  b.begin(0x06).u64(0).u64(0).u64(std::uint64_t{1} << 40).u32(0).str("zstd").u64(8).u64(0).end();
  McapReader reader{std::span<const std::byte>(b.bytes())};
  const McapReadResult r = reader.read_messages([](const McapMessageView&) { return true; });
  EXPECT_FALSE(r.error.empty());
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.messages, 0u);
}

// Random mutations of a valid file: both reads must end with a status (ASan/UBSan builds check the
// memory side; the fuzz target in tests/fuzz goes further).
TEST(McapReader, SurvivesRandomByteCorruption) {
  const fs::path path = write_recording("mutate.mcap", McapCompression::kLz4, nullptr, 120, 1024);
  const std::vector<std::byte> original = read_file(path);
  std::mt19937 rng(99);
  McapReaderOptions options;
  options.max_chunk_uncompressed_bytes = 1 << 20;
  for (int iteration = 0; iteration < 400; ++iteration) {
    std::vector<std::byte> bytes = original;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<std::byte>(rng());
    if (rng() % 4 == 0) bytes.resize(rng() % bytes.size());
    try {
      McapReader reader{std::span<const std::byte>(bytes), options};
      std::uint64_t n = 0;
      const McapReadResult r = reader.read_messages([&](const McapMessageView&) {
        ++n;
        return true;
      });
      EXPECT_EQ(r.messages, n);
      EXPECT_LE(r.valid_end_offset, bytes.size());
      (void)reader.read_messages_indexed([](const McapMessageView&) { return true; });
    } catch (const std::runtime_error&) {
      // bad magic/header after mutation: acceptable
    }
  }
}

}  // namespace
}  // namespace cairn
