#pragma once
// One bound IPv4 UDP socket delivering one datagram per call into the caller's buffer (zero allocation
// per receive), stamped with the kernel receive time converted to CLOCK_MONOTONIC.
//
// Threading: one thread receives; counters() may be read from any thread. Construction throws
// std::runtime_error naming address:port (bind failures, bad address); receive never throws.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

struct UdpReceiverOptions {
  std::string bind_address = "0.0.0.0";  // IPv4 dotted quad to bind; 0.0.0.0 also receives broadcast
  std::uint16_t port = 0;                // 0 = an ephemeral port (tests); see bound_port()
  int receive_buffer_bytes = 8 * 1024 * 1024;  // requested SO_RCVBUF; 0 keeps the system default
  std::optional<std::string> multicast_group;  // IPv4 group to join (IP_ADD_MEMBERSHIP), if any
  std::string multicast_interface_address = "0.0.0.0";  // local interface address for the join
  bool kernel_timestamps = true;  // SO_TIMESTAMPNS; false stamps monotonic_now() after recv
  std::size_t max_batch = 32;     // capacity of receive_batch(), preallocated at construction
};

class UdpReceiver {
 public:
  explicit UdpReceiver(UdpReceiverOptions options);
  UdpReceiver(UdpReceiver&&) noexcept;
  UdpReceiver& operator=(UdpReceiver&&) noexcept;
  ~UdpReceiver();

  // Waits up to `timeout` for one datagram and copies it into `buffer`. kTimeout (bytes 0) when none
  // arrived or the wait was interrupted; kTruncated when the datagram was larger than the buffer (the
  // first buffer.size() bytes are kept); kDisconnected on ENETDOWN; kError with errno otherwise.
  ReceiveResult receive(std::span<std::byte> buffer, Duration timeout);

  // recvmmsg(): waits up to `timeout` for the first datagram, then takes every datagram already queued,
  // up to min(buffers.size(), results.size(), max_batch), datagram i into buffers[i] with results[i].
  // Returns how many datagrams were received; 0 means timeout or error, and results[0] (when results is
  // non-empty) then says which.
  std::size_t receive_batch(std::span<const std::span<std::byte>> buffers,
                            std::span<ReceiveResult> results, Duration timeout);

  // Non-blocking single receive: kTimeout immediately when nothing is queued (not counted as timeout).
  // UdpReceiverSet uses it after poll() reported the socket readable.
  ReceiveResult receive_now(std::span<std::byte> buffer);

  int fd() const { return fd_.get(); }
  std::uint16_t bound_port() const { return bound_port_; }
  // What the kernel granted for SO_RCVBUF as getsockopt() reports it (the kernel doubles the request
  // for bookkeeping and caps it at net.core.rmem_max unless SO_RCVBUFFORCE was allowed).
  int granted_receive_buffer_bytes() const { return granted_receive_buffer_bytes_; }
  const UdpReceiverOptions& options() const { return options_; }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }

 private:
  struct BatchStorage;
  // Fills `result` from one recvmsg(); returns false when the socket had nothing queued (EAGAIN).
  bool receive_one(std::span<std::byte> buffer, ReceiveResult& result);

  UdpReceiverOptions options_;
  UniqueFd fd_;
  std::uint16_t bound_port_ = 0;
  int granted_receive_buffer_bytes_ = 0;
  std::unique_ptr<TransportCounters> counters_;  // heap so the receiver stays movable
  std::unique_ptr<BatchStorage> batch_;
};

}  // namespace cairn::drivers
