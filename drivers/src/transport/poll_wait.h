#pragma once
// Private helpers shared by the transports (not installed, not part of the public API).

#include <poll.h>

#include <cstddef>
#include <span>
#include <string>

#include "cairn/core/time.h"

namespace cairn::drivers::detail {

// ppoll() with a nanosecond timeout; a negative timeout is treated as zero. Returns ppoll's result
// (number of ready descriptors, 0 on timeout, -1 with errno).
int poll_for(pollfd* fds, nfds_t count, Duration timeout);

// What one read of a non-blocking byte stream (tty, pty, FIFO) gave; the callers map it to their own
// ReceiveResult and counters (they treat hang-ups differently).
struct StreamReadOutcome {
  enum class Kind {
    kData,         // `bytes` > 0 were read; `receive_time` right after the read
    kEndOfFile,    // read() returned 0: FIFO without a writer, tty hung up
    kInterrupted,  // EINTR in read() or poll()
    kReadError,    // read() failed with `error_number` (not EAGAIN)
    kPollError,    // poll() failed with `error_number` (not EINTR)
    kInvalid,      // poll() reported POLLNVAL
    kTimeout,      // nothing within the timeout (or an empty buffer)
  };
  Kind kind = Kind::kTimeout;
  std::size_t bytes = 0;
  int error_number = 0;
  Time receive_time;
};

// read(); when nothing is there, one poll() for up to `timeout` and read() again (POLLHUP/POLLERR: the
// second read drains what is left or reports the error).
StreamReadOutcome read_stream_once(int fd, std::span<std::byte> buffer, Duration timeout);

// "<what>: <strerror(errno_value)>" for start-up exceptions.
std::string errno_message(const std::string& what, int errno_value);

}  // namespace cairn::drivers::detail
