#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <array>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/transport/serial_port.h"

namespace cairn::drivers {
namespace {

constexpr Duration kWait = Duration::milliseconds(500);

// A pseudo-terminal pair: the test plays the device on the master, SerialPort opens the slave.
class PtyPair {
 public:
  PtyPair() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) return;
    const char* name = ::ptsname(master_);
    if (name != nullptr) slave_path_ = name;
  }
  ~PtyPair() { close_master(); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  bool ok() const { return master_ >= 0 && !slave_path_.empty(); }
  const std::string& slave_path() const { return slave_path_; }
  void write_to_device_side(const std::string& bytes) {
    ASSERT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  std::string read_from_device_side(std::size_t expected) {
    std::string out;
    while (out.size() < expected) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 500) <= 0) break;
      char chunk[256];
      const ssize_t n = ::read(master_, chunk, sizeof(chunk));
      if (n <= 0) break;
      out.append(chunk, static_cast<std::size_t>(n));
    }
    return out;
  }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  std::string slave_path_;
};

SerialPortOptions options_for(const PtyPair& pty, int baud = 115200) {
  SerialPortOptions options;
  options.device_path = pty.slave_path();
  options.baud_rate = baud;
  return options;
}

std::string as_string(std::span<const std::byte> bytes) {
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

TEST(SerialPort, ReadsBytesWrittenByTheDeviceUnmodifiedInRawMode) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty));
  // Bytes a cooked tty would alter: CR, LF, ^C, ^D, XON/XOFF, 0xFA (Xbus preamble) and NUL.
  const std::string device_bytes("\xFA\xFF\x36\r\n\x03\x04\x11\x13\x00\x7F", 11);
  const Time before = monotonic_now();
  pty.write_to_device_side(device_bytes);
  std::array<std::byte, 64> buffer{};
  std::string got;
  ReceiveResult last;
  while (got.size() < device_bytes.size()) {
    last = port.read(buffer, kWait);
    ASSERT_EQ(last.status, ReceiveStatus::kOk) << to_string(last.status);
    got += as_string(std::span(buffer).first(last.bytes));
  }
  EXPECT_EQ(got, device_bytes);
  EXPECT_GE(last.receive_time, before);
  EXPECT_LE(last.receive_time, monotonic_now());
  EXPECT_EQ(port.counters().bytes, device_bytes.size());
}

TEST(SerialPort, ReturnsTimeoutWithZeroBytesWhenTheLineIsQuiet) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty));
  std::array<std::byte, 64> buffer{};
  const Time start = monotonic_now();
  const ReceiveResult r = port.read(buffer, Duration::milliseconds(30));
  EXPECT_TRUE(r.timed_out());
  EXPECT_EQ(r.bytes, 0U);
  EXPECT_GE(monotonic_now() - start, Duration::milliseconds(25));
  EXPECT_EQ(port.counters().timeouts, 1U);
}

TEST(SerialPort, ReadsAtMostTheBufferSizePerChunk) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty));
  pty.write_to_device_side("abcdefghij");
  std::array<std::byte, 4> buffer{};
  std::string got;
  while (got.size() < 10) {
    const ReceiveResult r = port.read(buffer, kWait);
    ASSERT_TRUE(r.ok());
    ASSERT_LE(r.bytes, 4U);
    got += as_string(std::span(buffer).first(r.bytes));
  }
  EXPECT_EQ(got, "abcdefghij");
}

TEST(SerialPort, WritesConfigurationCommandsToTheDevice) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty, 921600));
  const std::string command("\xFA\xFF\x30\x00\xD1", 5);  // Xbus GoToConfig
  const auto written = port.write(std::as_bytes(std::span(command)), kWait);
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_EQ(*written, 5U);
  EXPECT_EQ(pty.read_from_device_side(5), command);
}

TEST(SerialPort, ReportsDisconnectWhenTheDeviceSideCloses) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty));
  pty.close_master();
  std::array<std::byte, 16> buffer{};
  const ReceiveResult r = port.read(buffer, kWait);
  EXPECT_EQ(r.status, ReceiveStatus::kDisconnected) << to_string(r.status);
  EXPECT_EQ(port.counters().disconnects, 1U);
}

TEST(SerialPort, AcceptsEverySupportedBaudRateAndChangesItLater) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  const auto rates = supported_serial_baud_rates();
  ASSERT_FALSE(rates.empty());
  EXPECT_EQ(rates.front(), 9600);
  EXPECT_EQ(rates.back(), 4000000);
  SerialPort port(options_for(pty, 9600));
  for (const int rate : rates) {
    EXPECT_NO_THROW(port.set_baud_rate(rate)) << rate;
    EXPECT_EQ(port.baud_rate(), rate);
  }
}

TEST(SerialPort, RejectsUnsupportedBaudRateNamingTheDevice) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  try {
    SerialPort port(options_for(pty, 14400));
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(pty.slave_path()), std::string::npos) << what;
    EXPECT_NE(what.find("14400"), std::string::npos) << what;
  }
}

TEST(SerialPort, MissingDeviceIsAClearErrorNamingThePath) {
  SerialPortOptions options;
  options.device_path = "/dev/ttyCAIRN-does-not-exist";
  try {
    SerialPort port(options);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/ttyCAIRN-does-not-exist"), std::string::npos) << e.what();
  }
}

TEST(SerialPort, RefusesAFileThatIsNotATerminal) {
  SerialPortOptions options;
  options.device_path = "/dev/null";
  try {
    SerialPort port(options);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a terminal"), std::string::npos) << e.what();
  }
}

TEST(SerialPort, LowLatencyRequestIsIgnoredOnPtys) {
  PtyPair pty;
  if (!pty.ok()) GTEST_SKIP() << "posix_openpt unavailable";
  SerialPort port(options_for(pty));
  EXPECT_FALSE(port.low_latency_enabled());  // ptys do not implement TIOCSSERIAL
}

}  // namespace
}  // namespace cairn::drivers
