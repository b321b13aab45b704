// A recorder killed with SIGKILL loses at most the open chunk: every message older than
// chunk_max_duration (+ poll period) before the kill is complete on disk and readable.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/mcap_reader.h"
#include "cairn/core/mcap_writer.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void run_recorder(const fs::path& path) {
  try {
    McapWriterOptions options;
    options.chunk_max_duration = Duration::milliseconds(500);
    McapWriter writer(path, options);
    const auto ch = writer.add_channel("/imu", "raw", 0);
    std::vector<std::byte> data(200);
    // 2000 messages/s; poll() between them as the recorder thread does.
    Time next = monotonic_now();
    for (std::uint64_t i = 0;; ++i) {
      const Time now = monotonic_now();
      for (std::size_t k = 0; k < 8; ++k) data[k] = static_cast<std::byte>(i >> (8 * k));
      writer.write(ch, now, now, data);
      writer.poll();
      next += Duration::microseconds(500);
      const Duration wait = next - monotonic_now();
      if (wait > Duration{}) std::this_thread::sleep_for(std::chrono::nanoseconds(wait.ns()));
    }
  } catch (...) {
    ::_exit(3);
  }
}

TEST(McapSigkill, EveryMessageOlderThanOneSecondSurvivesAKill) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_mcap_sigkill_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "killed.mcap";

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) run_recorder(path);

  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  const Time kill_time = monotonic_now();
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "recorder exited by itself with status " << WEXITSTATUS(status);

  McapReader reader(path);
  EXPECT_FALSE(reader.has_summary());
  ASSERT_EQ(reader.channels().size(), 1u);
  std::uint64_t expected_sequence = 0;
  bool contiguous = true;
  Time last_log_time;
  std::uint64_t older_than_cutoff = 0;
  const Time cutoff = kill_time - Duration::seconds(1.0);
  const McapReadResult r = reader.read_messages([&](const McapMessageView& m) {
    if (m.sequence != expected_sequence) contiguous = false;
    ++expected_sequence;
    last_log_time = m.log_time;
    if (m.log_time < cutoff) ++older_than_cutoff;
    // The payload carries the writer's loop counter: it must match the sequence.
    std::uint64_t counter = 0;
    for (std::size_t k = 0; k < 8; ++k) counter |= static_cast<std::uint64_t>(m.data[k]) << (8 * k);
    if (counter != m.sequence) contiguous = false;
    return true;
  });
  EXPECT_TRUE(r.truncated) << r.error;
  EXPECT_FALSE(r.crc_mismatch);
  EXPECT_TRUE(contiguous) << "sequence gap before message " << expected_sequence;
  EXPECT_GT(r.chunks, 2u);
  // No gaps from 0 and the last message is newer than the cutoff, so every older one is present.
  EXPECT_GT(last_log_time, cutoff) << "last message is " << to_string(kill_time - last_log_time) << " before the kill";
  EXPECT_GT(older_than_cutoff, 1000u) << "about 1.5 s at 2000 msg/s should precede the cutoff";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn
