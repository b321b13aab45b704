#include "cairn/drivers/transport/udp_receiver_set.h"

#include <cerrno>
#include <stdexcept>

#include "poll_wait.h"

namespace cairn::drivers {

UdpReceiverSet::UdpReceiverSet(std::vector<UdpReceiver> receivers) : receivers_(std::move(receivers)) {
  if (receivers_.empty()) throw std::invalid_argument("UdpReceiverSet needs at least one receiver");
  poll_fds_.reserve(receivers_.size());
  for (const UdpReceiver& r : receivers_) poll_fds_.push_back(pollfd{r.fd(), POLLIN, 0});
  ready_.assign(receivers_.size(), false);
}

ReceiveResult UdpReceiverSet::receive(std::span<std::byte> buffer, Duration timeout) {
  const std::size_t n = receivers_.size();
  int polls = 0;
  while (true) {
    while (ready_count_ > 0) {
      const std::size_t i = next_;
      next_ = (next_ + 1) % n;
      if (!ready_[i]) continue;
      ready_[i] = false;
      --ready_count_;
      ReceiveResult result = receivers_[i].receive_now(buffer);
      if (result.status == ReceiveStatus::kTimeout) continue;  // drained since the poll
      result.stream_index = i;
      return result;
    }
    if (polls == 2) break;
    // A second poll (zero timeout) only follows a wake-up that was spurious for every socket.
    const int ready = detail::poll_for(poll_fds_.data(), poll_fds_.size(), polls == 0 ? timeout : Duration());
    ++polls;
    if (ready < 0) {
      ReceiveResult result;
      result.receive_time = monotonic_now();
      if (errno != EINTR) {
        result.status = ReceiveStatus::kError;
        result.error_number = errno;
      }
      return result;
    }
    if (ready == 0) break;
    for (std::size_t i = 0; i < n; ++i) {
      ready_[i] = (poll_fds_[i].revents & (POLLIN | POLLERR)) != 0;
      if (ready_[i]) ++ready_count_;
    }
  }
  ReceiveResult result;
  result.status = ReceiveStatus::kTimeout;
  return result;
}

}  // namespace cairn::drivers
