#pragma once
// Private helpers shared by the transports (not installed, not part of the public API).

#include <poll.h>

#include <string>

#include "cairn/core/time.h"

namespace cairn::drivers::detail {

// ppoll() with a nanosecond timeout; a negative timeout is treated as zero. Returns ppoll's result
// (number of ready descriptors, 0 on timeout, -1 with errno).
int poll_for(pollfd* fds, nfds_t count, Duration timeout);

// "<what>: <strerror(errno_value)>" for start-up exceptions.
std::string errno_message(const std::string& what, int errno_value);

}  // namespace cairn::drivers::detail
