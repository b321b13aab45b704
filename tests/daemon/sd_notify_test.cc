#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/sd_notify.h"

namespace cairn::daemon {
namespace {

// Plays systemd: a datagram socket bound to a path or an abstract name, read back with a timeout.
class FakeSystemd {
 public:
  explicit FakeSystemd(const std::string& notify_socket) : name_(notify_socket) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::string path = notify_socket;
    socklen_t length = 0;
    if (path[0] == '@') {
      path[0] = '\0';
      length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size());
    } else {
      length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() + 1);
    }
    std::memcpy(address.sun_path, path.data(), path.size());
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&address), length) == 0;
    timeval tv{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    ::setenv("NOTIFY_SOCKET", notify_socket.c_str(), 1);
  }
  ~FakeSystemd() {
    ::unsetenv("NOTIFY_SOCKET");
    ::close(fd_);
    if (name_[0] == '/') std::filesystem::remove(name_);
  }
  FakeSystemd(const FakeSystemd&) = delete;
  FakeSystemd& operator=(const FakeSystemd&) = delete;

  bool bound() const { return bound_; }
  // The next datagram, or nullopt after 1 s.
  std::optional<std::string> next() {
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(n));
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool bound_ = false;
};

std::string temp_socket_path() {
  return (std::filesystem::temp_directory_path() / ("cairn-notify-" + std::to_string(::getpid()) + ".sock"))
      .string();
}

void expect_every_message_kind(SdNotifier& notifier, FakeSystemd& systemd) {
  ASSERT_TRUE(notifier.enabled());
  ASSERT_TRUE(notifier.ready().ok());
  EXPECT_EQ(systemd.next(), "READY=1");
  ASSERT_TRUE(notifier.status("mapping: 3 sources alive").ok());
  EXPECT_EQ(systemd.next(), "STATUS=mapping: 3 sources alive");
  ASSERT_TRUE(notifier.watchdog().ok());
  EXPECT_EQ(systemd.next(), "WATCHDOG=1");
  ASSERT_TRUE(notifier.reloading().ok());
  EXPECT_EQ(systemd.next(), "RELOADING=1");
  ASSERT_TRUE(notifier.stopping().ok());
  EXPECT_EQ(systemd.next(), "STOPPING=1");
  ASSERT_TRUE(notifier.send("READY=1\nSTATUS=up").ok());
  EXPECT_EQ(systemd.next(), "READY=1\nSTATUS=up");
}

TEST(SdNotifier, SendsEachMessageKindToPathSocket) {
  FakeSystemd systemd(temp_socket_path());
  ASSERT_TRUE(systemd.bound());
  SdNotifier notifier;
  EXPECT_EQ(notifier.socket_name(), temp_socket_path());
  expect_every_message_kind(notifier, systemd);
}

TEST(SdNotifier, SendsEachMessageKindToAbstractSocket) {
  FakeSystemd systemd("@cairn-notify-test-" + std::to_string(::getpid()));
  ASSERT_TRUE(systemd.bound());
  SdNotifier notifier;
  expect_every_message_kind(notifier, systemd);
}

TEST(SdNotifier, StatusWithNewlineStaysOneAssignment) {
  FakeSystemd systemd(temp_socket_path());
  SdNotifier notifier;
  ASSERT_TRUE(notifier.status("line one\nREADY=1").ok());
  EXPECT_EQ(systemd.next(), "STATUS=line one READY=1");
}

TEST(SdNotifier, IsANoOpWithoutNotifySocket) {
  ::unsetenv("NOTIFY_SOCKET");
  SdNotifier notifier;
  EXPECT_FALSE(notifier.enabled());
  EXPECT_TRUE(notifier.ready().ok());
  EXPECT_TRUE(notifier.watchdog().ok());
  EXPECT_TRUE(notifier.status("x").ok());
  EXPECT_TRUE(notifier.stopping().ok());
}

TEST(SdNotifier, ReportsSendFailureWhenNobodyListens) {
  const std::string path = temp_socket_path() + ".absent";
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  SdNotifier notifier;
  const Result<void> r = notifier.ready();
  ::unsetenv("NOTIFY_SOCKET");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error().message;
}

TEST(SdNotifier, RejectsRelativeNotifySocket) {
  ::setenv("NOTIFY_SOCKET", "relative/notify", 1);
  EXPECT_THROW(SdNotifier(), std::invalid_argument);
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(SdNotifier, ReadsWatchdogIntervalForOwnPid) {
  ::setenv("WATCHDOG_USEC", "2000000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  const SdNotifier mine;
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  const SdNotifier someone_elses;
  ::unsetenv("WATCHDOG_PID");
  const SdNotifier no_pid;
  ::unsetenv("WATCHDOG_USEC");
  const SdNotifier no_watchdog;
  EXPECT_EQ(mine.watchdog_interval(), Duration::seconds(2.0));
  EXPECT_EQ(someone_elses.watchdog_interval(), std::nullopt);
  EXPECT_EQ(no_pid.watchdog_interval(), Duration::seconds(2.0));
  EXPECT_EQ(no_watchdog.watchdog_interval(), std::nullopt);
}

TEST(SdNotifier, WatchdogEnvironmentParsingRejectsMalformedValues) {
  EXPECT_EQ(parse_watchdog_environment("500000", nullptr, 42), Duration::milliseconds(500));
  EXPECT_EQ(parse_watchdog_environment("500000", "42", 42), Duration::milliseconds(500));
  EXPECT_EQ(parse_watchdog_environment("500000", "43", 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment("500000", "4x", 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment("0", nullptr, 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment("-5", nullptr, 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment("2s", nullptr, 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment("", nullptr, 42), std::nullopt);
  EXPECT_EQ(parse_watchdog_environment(nullptr, "42", 42), std::nullopt);
}

}  // namespace
}  // namespace cairn::daemon
