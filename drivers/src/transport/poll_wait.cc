#include "poll_wait.h"

#include <unistd.h>

#include <cerrno>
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

StreamReadOutcome read_stream_once(int fd, std::span<std::byte> buffer, Duration timeout) {
  using Kind = StreamReadOutcome::Kind;
  StreamReadOutcome out;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n > 0) {
      out.receive_time = monotonic_now();
      out.kind = Kind::kData;
      out.bytes = static_cast<std::size_t>(n);
      return out;
    }
    if (n == 0) {
      if (buffer.empty()) break;
      out.kind = Kind::kEndOfFile;
      return out;
    }
    if (errno == EINTR) {
      out.kind = Kind::kInterrupted;
      return out;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      out.kind = Kind::kReadError;
      out.error_number = errno;
      return out;
    }
    if (attempt == 1) break;
    pollfd p{fd, POLLIN, 0};
    const int ready = poll_for(&p, 1, timeout);
    if (ready < 0) {
      out.kind = errno == EINTR ? Kind::kInterrupted : Kind::kPollError;
      out.error_number = errno;
      return out;
    }
    if (ready == 0) break;
    if ((p.revents & POLLNVAL) != 0) {
      out.kind = Kind::kInvalid;
      return out;
    }
  }
  out.kind = Kind::kTimeout;
  return out;
}

std::string errno_message(const std::string& what, int errno_value) {
  return what + ": " + std::strerror(errno_value);
}

}  // namespace cairn::drivers::detail
