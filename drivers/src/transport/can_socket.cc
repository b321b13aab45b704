#include "cairn/drivers/transport/can_socket.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <utility>

#include "cairn/drivers/transport/socket_timestamp.h"
#include "poll_wait.h"

namespace cairn::drivers {
namespace {

static_assert(kCanFrameBytes == CAN_MTU);
static_assert(kCanFdFrameBytes == CANFD_MTU);

constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

struct alignas(cmsghdr) ControlBuffer {
  unsigned char bytes[kControlBytes];
};

}  // namespace

CanSocket::CanSocket(CanSocketOptions options)
    : options_(std::move(options)), counters_(std::make_unique<TransportCounters>()) {
  const std::string context = "CAN interface '" + options_.interface_name + "'";
  if (options_.interface_name.empty() || options_.interface_name.size() >= IFNAMSIZ) {
    throw std::runtime_error(context + ": an interface name has 1 to " + std::to_string(IFNAMSIZ - 1) +
                             " characters");
  }
  // Resolve the name first (works without SocketCAN support) so a typo is reported as such.
  const unsigned index = ::if_nametoindex(options_.interface_name.c_str());
  if (index == 0) {
    throw std::runtime_error(context + " does not exist (check `ip link show`; for tests: "
                             "ip link add dev vcan0 type vcan && ip link set up vcan0)");
  }
  interface_index_ = static_cast<int>(index);

  fd_.reset(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW));
  if (!fd_.valid()) {
    throw std::runtime_error(detail::errno_message(
        "SocketCAN not available: " + context + ": socket(PF_CAN, SOCK_RAW, CAN_RAW) failed (kernel without "
        "AF_CAN, or modules can/can_raw not loaded?)", errno));
  }
  const auto set_option = [&](int level, int name, const void* value, socklen_t size, const char* what) {
    if (::setsockopt(fd_.get(), level, name, value, size) != 0) {
      throw std::runtime_error(detail::errno_message(context + ": setsockopt(" + what + ")", errno));
    }
  };
  if (options_.fd_frames) {
    const int one = 1;
    set_option(SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &one, sizeof(one), "CAN_RAW_FD_FRAMES");
  }
  if (options_.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    set_option(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask), "CAN_RAW_ERR_FILTER");
  }
  if (options_.receive_own_messages) {
    const int one = 1;
    set_option(SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &one, sizeof(one), "CAN_RAW_RECV_OWN_MSGS");
  }
  if (!options_.filters.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(options_.filters.size());
    for (const CanIdFilter& f : options_.filters) filters.push_back(can_filter{f.can_id, f.mask});
    set_option(SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
               static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
  }
  if (options_.kernel_timestamps) {
    const int one = 1;
    set_option(SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof(one), "SO_TIMESTAMPNS");
  }
  const int one = 1;
  ::setsockopt(fd_.get(), SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one));  // drop counter, best effort

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = interface_index_;
  if (::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const int e = errno;
    throw std::runtime_error(detail::errno_message(
        context + ": bind()" + (e == ENODEV ? " (not a CAN interface?)" : ""), e));
  }
}

CanSocket::CanSocket(CanSocket&&) noexcept = default;
CanSocket& CanSocket::operator=(CanSocket&&) noexcept = default;
CanSocket::~CanSocket() = default;

ReceiveResult CanSocket::receive(std::span<std::byte> buffer, Duration timeout) {
  ReceiveResult result;
  const auto fail = [&](int e) {
    result = ReceiveResult{};
    result.receive_time = monotonic_now();
    if (e == EINTR) {
      counters_->add_interrupted();
      return result;  // kTimeout
    }
    result.error_number = e;
    if (e == ENETDOWN || e == ENODEV || e == ENXIO) {
      counters_->add_disconnect();
      result.status = ReceiveStatus::kDisconnected;
    } else {
      counters_->add_os_error();
      result.status = ReceiveStatus::kError;
    }
    return result;
  };
  for (int attempt = 0; attempt < 2; ++attempt) {
    iovec io{buffer.data(), buffer.size()};
    ControlBuffer control;
    msghdr message{};
    message.msg_iov = &io;
    message.msg_iovlen = 1;
    message.msg_control = control.bytes;
    message.msg_controllen = sizeof(control.bytes);
    const ssize_t n = ::recvmsg(fd_.get(), &message, MSG_DONTWAIT | MSG_TRUNC);
    if (n >= 0) {
      if (const auto drops = drop_count_from_cmsg(message)) counters_->set_kernel_drops(*drops);
      if (const auto stamp = monotonic_from_timestamp_cmsg(message)) {
        result.receive_time = *stamp;
        result.kernel_timestamp = true;
      } else {
        result.receive_time = monotonic_now();
        if (options_.kernel_timestamps) counters_->add_clock_fallback();
      }
      const auto size = static_cast<std::size_t>(n);
      if ((message.msg_flags & MSG_TRUNC) != 0 || size > buffer.size()) {
        counters_->add_truncated();
        result.status = ReceiveStatus::kTruncated;
        result.bytes = buffer.size();
        return result;
      }
      if (size != kCanFrameBytes && size != kCanFdFrameBytes) {
        counters_->add_malformed();
        result.status = ReceiveStatus::kError;
        result.error_number = EPROTO;
        result.bytes = size;
        return result;
      }
      std::uint32_t can_id = 0;
      std::memcpy(&can_id, buffer.data(), sizeof(can_id));  // host byte order (§4.1)
      if ((can_id & CAN_ERR_FLAG) != 0) counters_->add_error_frame();
      counters_->add_packet(size);
      result.status = ReceiveStatus::kOk;
      result.bytes = size;
      return result;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) return fail(errno);
    if (attempt == 1) break;
    pollfd p{fd_.get(), POLLIN, 0};
    const int ready = detail::poll_for(&p, 1, timeout);
    if (ready < 0) return fail(errno);
    if (ready == 0) break;
  }
  counters_->add_timeout();
  result = ReceiveResult{};
  result.status = ReceiveStatus::kTimeout;
  return result;
}

ReceiveResult CanSocket::send(std::span<const std::byte> frame) {
  ReceiveResult result;
  result.receive_time = monotonic_now();
  if (frame.size() != kCanFrameBytes && !(options_.fd_frames && frame.size() == kCanFdFrameBytes)) {
    result.status = ReceiveStatus::kError;
    result.error_number = EINVAL;
    return result;
  }
  const ssize_t n = ::send(fd_.get(), frame.data(), frame.size(), MSG_DONTWAIT);
  if (n < 0) {
    result.error_number = errno;
    result.status = (errno == ENETDOWN || errno == ENODEV) ? ReceiveStatus::kDisconnected : ReceiveStatus::kError;
    return result;
  }
  result.status = ReceiveStatus::kOk;
  result.bytes = static_cast<std::size_t>(n);
  return result;
}

}  // namespace cairn::drivers
