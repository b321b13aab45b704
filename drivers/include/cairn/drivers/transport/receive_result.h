#pragma once
// The outcome of one receive call on a device transport (UDP, serial, SocketCAN). Unlike Result<T>,
// whose Error owns a string, this is a plain value so a receive loop never allocates, even on errors.
// A timeout is not an error: status kTimeout with bytes == 0 lets the thread check its stop flag.

#include <cstddef>
#include <cstdint>

#include "cairn/core/time.h"

namespace cairn::drivers {

enum class ReceiveStatus : std::uint8_t {
  kOk = 0,         // `bytes` bytes were written into the caller's buffer
  kTimeout,        // nothing arrived within the poll timeout; bytes == 0
  kTruncated,      // the datagram/frame was larger than the buffer; `bytes` = bytes kept (the buffer size)
  kDisconnected,   // the device went away (serial hang-up, EIO, network interface down); reopen it
  kError,          // any other OS error; `error_number` holds errno
};

const char* to_string(ReceiveStatus status);

struct ReceiveResult {
  ReceiveStatus status = ReceiveStatus::kTimeout;
  std::size_t bytes = 0;
  // Host CLOCK_MONOTONIC time of arrival: the kernel socket timestamp converted from CLOCK_REALTIME
  // when available (`kernel_timestamp`), else monotonic_now() right after the read returned.
  Time receive_time;
  bool kernel_timestamp = false;
  // UdpReceiverSet: which of its receivers (index in construction order) produced the datagram.
  std::size_t stream_index = 0;
  // UDP only: sender IPv4 address and port, host byte order (lets a caller tell two sensors apart that
  // send to the same port).
  std::uint32_t source_ipv4 = 0;
  std::uint16_t source_port = 0;
  int error_number = 0;  // errno for kError / kDisconnected, else 0

  bool ok() const { return status == ReceiveStatus::kOk; }
  bool timed_out() const { return status == ReceiveStatus::kTimeout; }
};

}  // namespace cairn::drivers
