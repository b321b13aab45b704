#pragma once
// Several UdpReceivers served by one thread (e.g. a lidar's data and telemetry ports, or several
// sensors): one poll() over all sockets, one datagram per call, with ReceiveResult::stream_index naming
// the receiver (its index in the constructor's vector). Sockets that poll() reported readable are
// served round-robin before polling again, so a flooding port cannot starve the others.
//
// Threading: one thread calls receive(); receiver(i).counters() may be read from any thread.

#include <cstddef>
#include <span>
#include <vector>

#include <poll.h>

#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/udp_receiver.h"

namespace cairn::drivers {

class UdpReceiverSet {
 public:
  // Throws std::invalid_argument when `receivers` is empty.
  explicit UdpReceiverSet(std::vector<UdpReceiver> receivers);

  // Waits up to `timeout` for a datagram on any socket; see UdpReceiver::receive for the statuses.
  // Allocation-free.
  ReceiveResult receive(std::span<std::byte> buffer, Duration timeout);

  std::size_t size() const { return receivers_.size(); }
  UdpReceiver& receiver(std::size_t index) { return receivers_.at(index); }
  const UdpReceiver& receiver(std::size_t index) const { return receivers_.at(index); }

 private:
  std::vector<UdpReceiver> receivers_;
  std::vector<pollfd> poll_fds_;
  std::vector<bool> ready_;      // readable according to the last poll(), not yet drained
  std::size_t ready_count_ = 0;
  std::size_t next_ = 0;         // round-robin cursor
};

}  // namespace cairn::drivers
