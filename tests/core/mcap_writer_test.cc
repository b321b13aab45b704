// McapWriter behaviour, read back with McapReader (the Node cross-check in tests/integration/mcap_js
// checks the same files against the reference TypeScript reader).

#include "cairn/core/mcap_writer.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/crc32.h"
#include "cairn/core/mcap_reader.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_mcap_writer_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::byte> bytes_of(std::string_view s) {
  const auto b = std::as_bytes(std::span<const char>(s.data(), s.size()));
  return {b.begin(), b.end()};
}

struct Written {
  std::uint16_t channel;
  Time log_time;
  Time publish_time;
  std::vector<std::byte> data;
};

struct ReadBack {
  std::uint16_t channel;
  std::uint32_t sequence;
  Time log_time;
  Time publish_time;
  std::vector<std::byte> data;
};

std::vector<ReadBack> read_all(const McapReader& reader, McapReadResult* result_out = nullptr) {
  std::vector<ReadBack> out;
  const McapReadResult r = reader.read_messages([&](const McapMessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    return true;
  });
  if (result_out != nullptr) *result_out = r;
  return out;
}

std::vector<std::byte> payload(std::mt19937& rng, std::size_t size) {
  std::vector<std::byte> out(size);
  // Compressible but not constant: slowly varying ranges with noise, like a lidar packet.
  std::uniform_int_distribution<int> noise(0, 7);
  int level = static_cast<int>(rng() % 200);
  for (std::size_t i = 0; i < size; ++i) {
    if (i % 16 == 0) level = (level + noise(rng)) % 256;
    out[i] = static_cast<std::byte>(level + noise(rng));
  }
  return out;
}

class McapWriterCompressionTest : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapWriterCompressionTest, RoundTripsMessagesOfSeveralChannelsInOrder) {
  const fs::path path = temp_file("roundtrip.mcap");
  McapWriterOptions options;
  options.compression = GetParam();
  options.chunk_size_bytes = 64 << 10;
  options.chunk_max_duration = Duration::seconds(60.0);
  std::vector<Written> written;
  McapWriter::Stats stats;
  {
    McapWriter writer(path, options);
    const auto schema_bytes = bytes_of("struct Packet { bytes data; }");
    const std::uint16_t schema = writer.add_schema("cairn.Packet", "cairn-idl", schema_bytes);
    const std::uint16_t lidar = writer.add_channel("/lidar/packets", "cdr", schema, {{"frame", "lidar"}});
    const std::uint16_t imu = writer.add_channel("/imu", "cdr", schema);
    const std::uint16_t log = writer.add_channel("/log", "json", 0, {{"a", "1"}, {"b", "2"}});
    writer.add_metadata("session", {{"robot", "cairn-1"}, {"operator", "test"}});

    std::mt19937 rng(42);
    const std::uint16_t ids[] = {lidar, imu, log};
    const std::size_t sizes[] = {1206, 48, 300};
    for (int i = 0; i < 3000; ++i) {
      const int k = static_cast<int>(rng() % 3);
      Written w{ids[k], Time::from_ns(1'000'000'000 + i * 1'000'000LL), Time::from_ns(999'000'000 + i * 1'000'000LL),
                payload(rng, sizes[k] + rng() % 16)};
      ASSERT_TRUE(writer.write(w.channel, w.log_time, w.publish_time, w.data));
      written.push_back(std::move(w));
    }
    writer.close();
    stats = writer.stats();
  }
  EXPECT_EQ(stats.messages, 3000u);
  EXPECT_GT(stats.chunks, 5u);
  EXPECT_EQ(stats.write_errors, 0u);
  EXPECT_EQ(stats.bytes_written, fs::file_size(path));

  McapReader reader(path);
  EXPECT_EQ(reader.profile(), "cairn");
  EXPECT_EQ(reader.library(), "cairn");
  ASSERT_TRUE(reader.has_summary()) << reader.summary_error();
  ASSERT_EQ(reader.schemas().size(), 1u);
  EXPECT_EQ(reader.schemas()[0].name, "cairn.Packet");
  EXPECT_EQ(reader.schemas()[0].data, bytes_of("struct Packet { bytes data; }"));
  ASSERT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.channels()[0].topic, "/lidar/packets");
  EXPECT_EQ(reader.channels()[0].schema_id, 1);
  EXPECT_EQ(reader.channels()[0].metadata.at("frame"), "lidar");
  EXPECT_EQ(reader.channels()[2].message_encoding, "json");
  EXPECT_EQ(reader.channels()[2].schema_id, 0);
  EXPECT_EQ(reader.channels()[2].metadata.size(), 2u);
  ASSERT_EQ(reader.metadata().size(), 1u);
  EXPECT_EQ(reader.metadata()[0].name, "session");
  EXPECT_EQ(reader.metadata()[0].entries.at("robot"), "cairn-1");
  EXPECT_EQ(reader.chunk_indexes().size(), stats.chunks);

  McapReadResult result;
  const auto got = read_all(reader, &result);
  EXPECT_TRUE(result.complete) << result.error;
  EXPECT_FALSE(result.truncated);
  EXPECT_EQ(result.chunks, stats.chunks);
  ASSERT_EQ(got.size(), written.size());
  std::map<std::uint16_t, std::uint32_t> next_sequence;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].channel, written[i].channel) << i;
    EXPECT_EQ(got[i].sequence, next_sequence[got[i].channel]++) << i;
    EXPECT_EQ(got[i].log_time, written[i].log_time) << i;
    EXPECT_EQ(got[i].publish_time, written[i].publish_time) << i;
    ASSERT_EQ(got[i].data, written[i].data) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapWriterCompressionTest,
                         ::testing::Values(McapCompression::kNone, McapCompression::kZstd, McapCompression::kLz4),
                         [](const auto& param_info) {
                           switch (param_info.param) {
                             case McapCompression::kNone: return std::string("None");
                             case McapCompression::kZstd: return std::string("Zstd");
                             case McapCompression::kLz4: return std::string("Lz4");
                           }
                           return std::string("Unknown");
                         });

TEST(McapWriter, CompressesChunksWithTheChosenAlgorithm) {
  for (const auto& [compression, name] : {std::pair{McapCompression::kNone, ""}, std::pair{McapCompression::kZstd, "zstd"},
                                         std::pair{McapCompression::kLz4, "lz4"}}) {
    const fs::path path = temp_file("compression.mcap");
    {
      McapWriterOptions options;
      options.compression = compression;
      McapWriter writer(path, options);
      const auto ch = writer.add_channel("/zeros", "raw", 0);
      const std::vector<std::byte> zeros(10000);
      for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer.write(ch, Time::from_ns(i), Time::from_ns(i), zeros));
    }
    McapReader reader(path);
    ASSERT_EQ(reader.chunk_indexes().size(), 1u);
    const McapChunkIndex& ci = reader.chunk_indexes()[0];
    EXPECT_EQ(ci.compression, name);
    EXPECT_EQ(ci.uncompressed_size, 10u * (10000 + 31));
    if (compression == McapCompression::kNone) {
      EXPECT_EQ(ci.compressed_size, ci.uncompressed_size);
    } else {
      EXPECT_LT(ci.compressed_size, ci.uncompressed_size / 20);
    }
  }
}

TEST(McapWriter, EmptyRecordingHasHeaderSummaryAndNoMessages) {
  const fs::path path = temp_file("empty.mcap");
  { McapWriter writer(path); }
  McapReader reader(path);
  EXPECT_TRUE(reader.has_summary()) << reader.summary_error();
  EXPECT_TRUE(reader.channels().empty());
  ASSERT_TRUE(reader.statistics().has_value());
  EXPECT_EQ(reader.statistics()->message_count, 0u);
  EXPECT_EQ(reader.statistics()->chunk_count, 0u);
  McapReadResult result;
  EXPECT_TRUE(read_all(reader, &result).empty());
  EXPECT_TRUE(result.complete) << result.error;
  const McapReadResult indexed = reader.read_messages_indexed([](const McapMessageView&) { return true; });
  EXPECT_TRUE(indexed.complete) << indexed.error;
  EXPECT_EQ(indexed.messages, 0u);
}

TEST(McapWriter, MessageLargerThanChunkSizeIsWrittenWhole) {
  const fs::path path = temp_file("large.mcap");
  std::mt19937 rng(7);
  const auto big = payload(rng, 300'000);
  const auto small = payload(rng, 100);
  {
    McapWriterOptions options;
    options.chunk_size_bytes = 64 << 10;
    McapWriter writer(path, options);
    const auto ch = writer.add_channel("/camera", "raw", 0);
    ASSERT_TRUE(writer.write(ch, Time::from_ns(1), Time::from_ns(1), small));
    ASSERT_TRUE(writer.write(ch, Time::from_ns(2), Time::from_ns(2), big));
    EXPECT_EQ(writer.stats().chunks, 1u);  // the big message filled the chunk past its size at once
    ASSERT_TRUE(writer.write(ch, Time::from_ns(3), Time::from_ns(3), small));
  }
  McapReader reader(path);
  const auto got = read_all(reader);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1].data, big);
  EXPECT_EQ(got[2].data, small);
  EXPECT_EQ(reader.chunk_indexes().size(), 2u);
}

TEST(McapWriter, PollClosesAChunkOnceItIsOlderThanTheMaxDuration) {
  const fs::path path = temp_file("age_poll.mcap");
  McapWriterOptions options;
  options.chunk_max_duration = Duration::milliseconds(40);
  McapWriter writer(path, options);
  const auto ch = writer.add_channel("/slow", "raw", 0);
  ASSERT_TRUE(writer.write(ch, Time::from_ns(10), Time::from_ns(10), bytes_of("first")));
  EXPECT_TRUE(writer.poll());
  EXPECT_EQ(writer.stats().chunks, 0u) << "a fresh chunk must stay open";
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_TRUE(writer.poll());
  EXPECT_EQ(writer.stats().chunks, 1u);

  // The chunk is on disk while the writer is still open: a reader of the unfinished file sees it.
  McapReader reader(path);
  EXPECT_FALSE(reader.has_summary());
  McapReadResult result;
  const auto got = read_all(reader, &result);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(result.truncated);
  EXPECT_EQ(result.valid_end_offset, fs::file_size(path));
  ASSERT_NE(reader.channel(ch), nullptr);
  EXPECT_EQ(reader.channel(ch)->topic, "/slow");
}

TEST(McapWriter, WriteClosesAChunkThatHasGrownOld) {
  const fs::path path = temp_file("age_write.mcap");
  McapWriterOptions options;
  options.chunk_max_duration = Duration::milliseconds(30);
  McapWriter writer(path, options);
  const auto ch = writer.add_channel("/t", "raw", 0);
  ASSERT_TRUE(writer.write(ch, Time::from_ns(1), Time::from_ns(1), bytes_of("a")));
  ASSERT_TRUE(writer.write(ch, Time::from_ns(2), Time::from_ns(2), bytes_of("b")));
  EXPECT_EQ(writer.stats().chunks, 0u);
  std::this_thread::sleep_for(std::chrono::milliseconds(45));
  ASSERT_TRUE(writer.write(ch, Time::from_ns(3), Time::from_ns(3), bytes_of("c")));
  EXPECT_EQ(writer.stats().chunks, 1u);
  EXPECT_TRUE(writer.flush_if_older_than(Duration::seconds(10.0)));
  EXPECT_EQ(writer.stats().chunks, 1u);
}

TEST(McapWriter, StatisticsCountPerChannelAndSpanNonMonotonicLogTimes) {
  const fs::path path = temp_file("stats.mcap");
  {
    McapWriterOptions options;
    options.chunk_size_bytes = 200;  // a few messages per chunk
    McapWriter writer(path, options);
    const auto a = writer.add_channel("/a", "raw", 0);
    const auto b = writer.add_channel("/b", "raw", 0);
    writer.add_channel("/never", "raw", 0);
    writer.add_metadata("m1", {});
    writer.add_metadata("m2", {{"k", "v"}});
    const std::int64_t times[] = {500, 100, 900, 50, 700, 60, 1000, 10, 300};
    int i = 0;
    for (std::int64_t t : times) {
      ASSERT_TRUE(writer.write(i++ % 3 == 0 ? b : a, Time::from_ns(t), Time::from_ns(t), bytes_of("payload-bytes")));
    }
  }
  McapReader reader(path);
  ASSERT_TRUE(reader.statistics().has_value());
  const McapStatistics& s = *reader.statistics();
  EXPECT_EQ(s.message_count, 9u);
  EXPECT_EQ(s.channel_count, 3u);
  EXPECT_EQ(s.schema_count, 0u);
  EXPECT_EQ(s.metadata_count, 2u);
  EXPECT_EQ(s.chunk_count, reader.chunk_indexes().size());
  EXPECT_GT(s.chunk_count, 1u);
  EXPECT_EQ(s.message_start_time, Time::from_ns(10));
  EXPECT_EQ(s.message_end_time, Time::from_ns(1000));
  EXPECT_EQ(s.channel_message_counts.at(1), 6u);
  EXPECT_EQ(s.channel_message_counts.at(2), 3u);
  EXPECT_EQ(s.channel_message_counts.at(3), 0u);
  Time chunk_min = Time::max();
  Time chunk_max = Time::min();
  for (const McapChunkIndex& ci : reader.chunk_indexes()) {
    EXPECT_LE(ci.message_start_time, ci.message_end_time);
    chunk_min = std::min(chunk_min, ci.message_start_time);
    chunk_max = std::max(chunk_max, ci.message_end_time);
  }
  EXPECT_EQ(chunk_min, Time::from_ns(10));
  EXPECT_EQ(chunk_max, Time::from_ns(1000));
  ASSERT_EQ(reader.metadata().size(), 2u);
  EXPECT_EQ(reader.metadata()[1].entries.at("k"), "v");
}

TEST(McapWriter, RejectsUnknownChannelAndWritesAfterClose) {
  const fs::path path = temp_file("reject.mcap");
  McapWriter writer(path);
  const auto ch = writer.add_channel("/x", "raw", 0);
  EXPECT_FALSE(writer.write(0, Time{}, Time{}, {}));
  EXPECT_FALSE(writer.write(static_cast<std::uint16_t>(ch + 1), Time{}, Time{}, {}));
  EXPECT_EQ(writer.stats().write_errors, 2u);
  EXPECT_THROW(writer.add_channel("/y", "raw", 5), std::runtime_error);
  writer.close();
  EXPECT_TRUE(writer.is_closed());
  EXPECT_FALSE(writer.write(ch, Time{}, Time{}, {}));
  EXPECT_THROW(writer.add_metadata("late", {}), std::runtime_error);
  writer.close();  // idempotent
}

TEST(McapWriter, ConstructorErrorNamesThePath) {
  const fs::path path = temp_file("no_such_dir") / "x.mcap";
  try {
    McapWriter writer(path);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

// Runs in a child process limited by RLIMIT_FSIZE so that ::write fails with EFBIG once the file is
// 64 KiB; the writer must report false, count the error, and keep the file a valid prefix.
TEST(McapWriter, WriteErrorReturnsFalseAndLeavesAReadableFile) {
  const fs::path path = temp_file("fsize.mcap");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{64 << 10, 64 << 10};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    int code = 0;
    try {
      McapWriterOptions options;
      options.compression = McapCompression::kNone;
      options.chunk_size_bytes = 8 << 10;
      McapWriter writer(path, options);
      const auto ch = writer.add_channel("/fill", "raw", 0);
      const std::vector<std::byte> data(1000, std::byte{0x5A});
      bool failed = false;
      for (int i = 0; i < 200 && !failed; ++i) failed = !writer.write(ch, Time::from_ns(i), Time::from_ns(i), data);
      if (!failed) code = 11;
      else if (writer.stats().write_errors == 0) code = 12;
      else if (writer.stats().bytes_written > (64u << 10)) code = 13;
      writer.close();
    } catch (...) {
      code = 14;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);

  McapReader reader(path);
  McapReadResult result;
  const auto got = read_all(reader, &result);
  EXPECT_GT(got.size(), 10u);
  EXPECT_TRUE(result.error.empty() || result.truncated) << result.error;
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].sequence, i);
}

TEST(Crc32, MatchesTheIeeeCheckValueAndChainsAcrossPieces) {
  const auto digits = bytes_of("123456789");
  EXPECT_EQ(crc32_ieee(digits), 0xCBF43926u);
  EXPECT_EQ(crc32_ieee({}), 0u);
  std::mt19937 rng(3);
  std::vector<std::byte> data(1000);
  for (auto& b : data) b = static_cast<std::byte>(rng());
  // Slow bitwise reference.
  std::uint32_t ref = 0xFFFFFFFFu;
  for (std::byte b : data) {
    ref ^= static_cast<std::uint32_t>(b);
    for (int k = 0; k < 8; ++k) ref = (ref & 1u) ? (ref >> 1) ^ 0xEDB88320u : ref >> 1;
  }
  ref = ~ref;
  EXPECT_EQ(crc32_ieee(data), ref);
  const std::span<const std::byte> all(data);
  EXPECT_EQ(crc32_ieee(all.subspan(333), crc32_ieee(all.subspan(0, 333))), ref);
}

}  // namespace
}  // namespace cairn
