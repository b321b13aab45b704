#include "poll_wait.h"

#include <cstring>
#include <ctime>

namespace cairn::drivers::detail {

int poll_for(pollfd* fds, nfds_t count, Duration timeout) {
  const std::int64_t ns = timeout.ns() > 0 ? timeout.ns() : 0;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ::ppoll(fds, count, &ts, nullptr);
}

std::string errno_message(const std::string& what, int errno_value) {
  return what + ": " + std::strerror(errno_value);
}

}  // namespace cairn::drivers::detail
