// ByteStreamReader: chunks from a FIFO or pty at a path; the writer going away is one kDisconnected,
// then the path is reopened at the configured interval (never spun on) and data resumes.

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "cairn/drivers/transport/byte_stream_reader.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_byte_stream_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(ByteStreamReader& reader, Duration timeout) {
  std::array<std::byte, 256> buffer{};
  const ReceiveResult r = reader.read(buffer, timeout);
  if (!r.ok()) return {};
  return std::string(reinterpret_cast<const char*>(buffer.data()), r.bytes);
}

void write_text(int fd, std::string_view text) { ASSERT_EQ(::write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size())); }

TEST(ByteStreamReader, RefusesARegularFileWhichWouldReplayOnEveryReopen) {
  const fs::path file = fresh_dir("regular") / "tracks.candump";
  std::ofstream(file) << "(1700000000.000000) can0 080#\n";
  EXPECT_THROW(ByteStreamReader(ByteStreamReaderOptions{file.string()}), std::runtime_error);
  EXPECT_THROW(ByteStreamReader(ByteStreamReaderOptions{(file.parent_path() / "missing").string()}),
               std::runtime_error);
}

TEST(ByteStreamReader, FifoOutlivesItsWritersWithoutADisconnect) {
  const fs::path fifo = fresh_dir("fifo") / "tracks.candump";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ByteStreamReader reader(ByteStreamReaderOptions{fifo.string(), Duration::milliseconds(100)});
  std::array<std::byte, 64> buffer{};
  EXPECT_EQ(reader.read(buffer, Duration::milliseconds(20)).status, ReceiveStatus::kTimeout);  // no writer yet
  for (const char* text : {"line one\n", "line two\n"}) {
    const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    ASSERT_GE(writer, 0);
    write_text(writer, text);
    ::close(writer);  // the gateway restarts
    EXPECT_EQ(read_text(reader, Duration::milliseconds(200)), text);
    EXPECT_EQ(reader.read(buffer, Duration::milliseconds(20)).status, ReceiveStatus::kTimeout);
  }
  EXPECT_EQ(reader.counters().disconnects, 0U);
  EXPECT_EQ(reader.reopen_counts().attempts, 0U);
}

TEST(ByteStreamReader, PtyMasterClosedIsADisconnectAndANewPtyAtTheSymlinkIsReopened) {
  const fs::path link = fresh_dir("pty") / "tracks";
  const auto open_pty = [&link](int& master) {
    master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    ASSERT_GE(master, 0);
    ASSERT_EQ(::grantpt(master), 0);
    ASSERT_EQ(::unlockpt(master), 0);
    char name[128];
    ASSERT_EQ(::ptsname_r(master, name, sizeof(name)), 0);
    fs::remove(link);
    fs::create_symlink(name, link);
  };
  int master = -1;
  open_pty(master);
  ByteStreamReader reader(ByteStreamReaderOptions{link.string(), Duration::milliseconds(50)});
  write_text(master, "abc\n");
  EXPECT_EQ(read_text(reader, Duration::milliseconds(200)), "abc\n");  // raw mode: bytes as written
  ::close(master);
  std::array<std::byte, 64> buffer{};
  ReceiveResult r;
  for (int i = 0; i < 5 && r.status != ReceiveStatus::kDisconnected; ++i) r = reader.read(buffer, Duration::milliseconds(50));
  EXPECT_EQ(r.status, ReceiveStatus::kDisconnected);

  // 500 ms without the pty (symlink gone) at a 50 ms reopen interval: paced attempts, not a spin.
  fs::remove(link);
  const auto start = std::chrono::steady_clock::now();
  int calls = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(500)) {
    EXPECT_EQ(reader.read(buffer, Duration::milliseconds(20)).status, ReceiveStatus::kTimeout);
    ++calls;
  }
  // Each call waits its 20 ms timeout except the ones that try the path (~10): a spin would be thousands.
  EXPECT_LE(calls, 60) << "the reader spins while the writer is away";
  EXPECT_GE(reader.reopen_counts().attempts, 5U);
  EXPECT_LE(reader.reopen_counts().attempts, 12U);
  EXPECT_EQ(reader.reopen_counts().reopened, 0U);

  open_pty(master);
  std::string got;
  for (int i = 0; i < 40 && got.empty(); ++i) {
    got = read_text(reader, Duration::milliseconds(20));
    if (reader.is_open() && got.empty()) write_text(master, "def\n");
  }
  EXPECT_EQ(got.substr(0, 4), "def\n");
  EXPECT_EQ(reader.reopen_counts().reopened, 1U);
  EXPECT_EQ(reader.counters().disconnects, 1U);
  ::close(master);
}

}  // namespace
}  // namespace cairn::drivers
