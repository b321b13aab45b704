#pragma once
// systemd's notification protocol (protocols.md §8.1), written out rather than hidden in libsystemd so
// it can be tested: each message is one datagram of newline-separated KEY=VALUE lines sent to the
// AF_UNIX socket named by $NOTIFY_SOCKET (a leading '@' names an abstract-namespace socket).
//
// Without NOTIFY_SOCKET (started by hand, not by a Type=notify unit) every method is a no-op that
// succeeds. The watchdog applies when WATCHDOG_USEC is set and WATCHDOG_PID is unset or our pid; ping
// with watchdog() every watchdog_interval() / 2, and only when every critical thread made progress.
//
// Threading: every method may be called from any thread (one sendto() per message, no shared state
// after construction). The environment is read once, at construction.

#include <optional>
#include <string>
#include <string_view>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::daemon {

class SdNotifier {
 public:
  // Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID. Throws std::invalid_argument when
  // NOTIFY_SOCKET is set but is neither an absolute path nor '@name', or is too long for sun_path;
  // std::runtime_error when the socket cannot be created.
  SdNotifier();

  bool enabled() const { return fd_.valid(); }
  const std::string& socket_name() const { return socket_name_; }

  Result<void> ready();                          // "READY=1"
  Result<void> status(std::string_view text);    // "STATUS=<text>", newlines replaced by spaces
  Result<void> watchdog();                       // "WATCHDOG=1"
  Result<void> stopping();                       // "STOPPING=1"
  Result<void> reloading();                      // "RELOADING=1" (finish with ready())
  // Sends `message` verbatim (several KEY=VALUE lines joined by '\n', e.g. "READY=1\nSTATUS=up").
  Result<void> send(std::string_view message);

  // The watchdog timeout (WATCHDOG_USEC) when the watchdog applies to this process, else nullopt.
  std::optional<Duration> watchdog_interval() const { return watchdog_interval_; }

 private:
  std::string socket_name_;   // as in NOTIFY_SOCKET
  std::string address_;       // sun_path bytes (abstract: leading NUL)
  drivers::UniqueFd fd_;
  std::optional<Duration> watchdog_interval_;
};

// Parses WATCHDOG_USEC / WATCHDOG_PID values the way sd_watchdog_enabled() does: nullopt when usec is
// missing, not a positive integer, or pid is set and differs from `own_pid`. Exposed for tests.
std::optional<Duration> parse_watchdog_environment(const char* watchdog_usec, const char* watchdog_pid,
                                                   long own_pid);

}  // namespace cairn::daemon
