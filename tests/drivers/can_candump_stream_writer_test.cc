// CandumpStreamWriter: frames go into a pty as `candump -L` lines that parse back to the same frames;
// FIFOs and regular files are refused at opening; a pty whose other side closed gives errors, not a
// crash, and is reopened at most every 0.5 s.

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/can/candump_log.h"
#include "cairn/drivers/can/candump_stream_writer.h"

namespace cairn::drivers {
namespace {

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    EXPECT_GE(master, 0);
    EXPECT_EQ(::grantpt(master), 0);
    EXPECT_EQ(::unlockpt(master), 0);
    slave = ::ptsname(master);
    termios t{};
    ::tcgetattr(master, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(master, TCSANOW, &t);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
  std::string read_all() const {
    std::string out;
    char buffer[512];
    ::fcntl(master, F_SETFL, O_NONBLOCK);
    for (ssize_t n; (n = ::read(master, buffer, sizeof(buffer))) > 0;) out.append(buffer, static_cast<std::size_t>(n));
    return out;
  }
};

TEST(CandumpStreamWriter, WritesOneParsableLinePerFrame) {
  Pty pty;
  CandumpStreamWriter writer(pty.slave);
  CanFrame a;
  a.id = 0x201;
  a.len = 4;
  a.data = {0xE8, 0x03, 0x00, 0x00};
  CanFrame b = a;
  b.id = 0x202;
  const Time wall = Time::from_ns(1766612345250000000);
  ASSERT_TRUE(writer.send(a, wall, monotonic_now()).ok());
  ASSERT_TRUE(writer.send(b, wall, monotonic_now()).ok());
  EXPECT_EQ(writer.stats().lines_sent, 2U);
  const std::string text = pty.read_all();
  EXPECT_EQ(text, "(1766612345.250000) can0 201#E8030000\n(1766612345.250000) can0 202#E8030000\n");
  const auto first = parse_candump_line(text.substr(0, text.find('\n')), 1);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->record.frame, a);
}

TEST(CandumpStreamWriter, RefusesAFifoAndARegularFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("cairn-candump-writer-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // so opening for writing does not fail with ENXIO
  try {
    CandumpStreamWriter w(fifo.string());
    FAIL() << "a FIFO was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a FIFO"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fifo.string()), std::string::npos) << e.what();
  }
  ::close(reader);
  std::ofstream(dir / "file") << "";
  EXPECT_THROW(CandumpStreamWriter((dir / "file").string()), std::runtime_error);
  EXPECT_THROW(CandumpStreamWriter((dir / "missing").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(CandumpStreamWriter, AClosedOtherSideGivesErrorsAndReopensAtMostEveryHalfSecond) {
  auto pty = std::make_unique<Pty>();
  CandumpStreamWriter writer(pty->slave);
  CanFrame f;
  f.id = 0x201;
  f.len = 4;
  const std::string slave = pty->slave;
  pty.reset();  // the simulator went away
  const Time t0 = Time::from_seconds(100.0);
  EXPECT_FALSE(writer.send(f, realtime_now(), t0).ok());
  EXPECT_FALSE(writer.send(f, realtime_now(), t0 + Duration::milliseconds(100)).ok());
  EXPECT_EQ(writer.stats().reopen_attempts, 0U) << "within 0.5 s of the failure";
  EXPECT_FALSE(writer.send(f, realtime_now(), t0 + Duration::milliseconds(600)).ok());
  EXPECT_EQ(writer.stats().reopen_attempts, 1U);
  EXPECT_EQ(writer.stats().refused, 3U);
}

}  // namespace
}  // namespace cairn::drivers
