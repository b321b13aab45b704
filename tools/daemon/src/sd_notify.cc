#include "cairn/daemon/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace cairn::daemon {
namespace {

template <typename T>
std::optional<T> parse_unsigned(const char* text) {
  if (text == nullptr || *text == '\0') return std::nullopt;
  T value{};
  const char* end = text + std::strlen(text);
  const auto [ptr, ec] = std::from_chars(text, end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

}  // namespace

std::optional<Duration> parse_watchdog_environment(const char* watchdog_usec, const char* watchdog_pid,
                                                   long own_pid) {
  const auto usec = parse_unsigned<unsigned long long>(watchdog_usec);
  if (!usec || *usec == 0 || *usec > static_cast<unsigned long long>(INT64_MAX / 1000)) return std::nullopt;
  if (watchdog_pid != nullptr) {
    const auto pid = parse_unsigned<long>(watchdog_pid);
    if (!pid || *pid != own_pid) return std::nullopt;
  }
  return Duration::microseconds(static_cast<std::int64_t>(*usec));
}

SdNotifier::SdNotifier()
    : watchdog_interval_(parse_watchdog_environment(std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"),
                                                    static_cast<long>(::getpid()))) {
  const char* name = std::getenv("NOTIFY_SOCKET");
  if (name == nullptr || *name == '\0') return;
  socket_name_ = name;
  if (socket_name_[0] != '/' && socket_name_[0] != '@') {
    throw std::invalid_argument("NOTIFY_SOCKET='" + socket_name_ +
                                "' is neither an absolute path nor an abstract socket name (@name)");
  }
  if (socket_name_.size() > sizeof(sockaddr_un::sun_path) - (socket_name_[0] == '/' ? 1 : 0)) {
    throw std::invalid_argument("NOTIFY_SOCKET='" + socket_name_ + "' is longer than a unix socket path allows");
  }
  address_ = socket_name_;
  if (address_[0] == '@') address_[0] = '\0';
  fd_.reset(::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd_.valid()) {
    throw std::runtime_error(std::string("sd_notify: socket(AF_UNIX, SOCK_DGRAM): ") + std::strerror(errno));
  }
}

Result<void> SdNotifier::send(std::string_view message) {
  if (!fd_.valid()) return {};
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, address_.data(), address_.size());
  // An abstract name is exactly as long as given (no terminating NUL counted); a path includes its NUL.
  const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size() +
                                             (address_[0] == '\0' ? 0 : 1));
  // MSG_NOSIGNAL: a vanished systemd must not kill us with SIGPIPE.
  const ssize_t n = ::sendto(fd_.get(), message.data(), message.size(), MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&address), length);
  if (n < 0) {
    return Error{"sd_notify to " + socket_name_ + ": " + std::strerror(errno)};
  }
  if (static_cast<std::size_t>(n) != message.size()) {
    return Error{"sd_notify to " + socket_name_ + ": short datagram"};
  }
  return {};
}

Result<void> SdNotifier::ready() { return send("READY=1"); }
Result<void> SdNotifier::watchdog() { return send("WATCHDOG=1"); }
Result<void> SdNotifier::stopping() { return send("STOPPING=1"); }
Result<void> SdNotifier::reloading() { return send("RELOADING=1"); }

Result<void> SdNotifier::status(std::string_view text) {
  if (!fd_.valid()) return {};
  std::string message = "STATUS=";
  message.reserve(message.size() + text.size());
  for (const char c : text) message.push_back(c == '\n' ? ' ' : c);
  return send(message);
}

}  // namespace cairn::daemon
