#include "cairn/drivers/transport/udp_receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <vector>

#include "cairn/core/logging.h"
#include "cairn/drivers/transport/socket_timestamp.h"
#include "poll_wait.h"

namespace cairn::drivers {
namespace {

constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

struct alignas(cmsghdr) ControlBuffer {
  unsigned char bytes[kControlBytes];
};

in_addr parse_ipv4(const std::string& text, const std::string& context) {
  in_addr address{};
  if (::inet_pton(AF_INET, text.c_str(), &address) != 1) {
    throw std::runtime_error(context + ": '" + text + "' is not an IPv4 address (expected a.b.c.d)");
  }
  return address;
}

void set_int_option(int fd, int level, int name, int value, const std::string& context, const char* what) {
  if (::setsockopt(fd, level, name, &value, sizeof(value)) != 0) {
    throw std::runtime_error(detail::errno_message(context + ": setsockopt(" + what + ")", errno));
  }
}

bool is_disconnect(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }

}  // namespace

struct UdpReceiver::BatchStorage {
  std::vector<mmsghdr> headers;
  std::vector<iovec> iovecs;
  std::vector<sockaddr_in> sources;
  std::vector<ControlBuffer> controls;
};

UdpReceiver::UdpReceiver(UdpReceiverOptions options)
    : options_(std::move(options)),
      counters_(std::make_unique<TransportCounters>()),
      batch_(std::make_unique<BatchStorage>()) {
  const std::string context = "UDP " + options_.bind_address + ":" + std::to_string(options_.port);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(options_.port);
  address.sin_addr = parse_ipv4(options_.bind_address, context);

  fd_.reset(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd_.valid()) throw std::runtime_error(detail::errno_message(context + ": socket()", errno));
  set_int_option(fd_.get(), SOL_SOCKET, SO_REUSEADDR, 1, context, "SO_REUSEADDR");

  if (options_.receive_buffer_bytes > 0) {
    // SO_RCVBUFFORCE passes net.core.rmem_max when CAP_NET_ADMIN is held; otherwise fall back.
    if (::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUFFORCE, &options_.receive_buffer_bytes,
                     sizeof(int)) != 0) {
      set_int_option(fd_.get(), SOL_SOCKET, SO_RCVBUF, options_.receive_buffer_bytes, context, "SO_RCVBUF");
    }
  }
  socklen_t length = sizeof(granted_receive_buffer_bytes_);
  ::getsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &granted_receive_buffer_bytes_, &length);
  if (options_.receive_buffer_bytes > 0 && granted_receive_buffer_bytes_ < options_.receive_buffer_bytes) {
    logger("drivers")->warn(
        "{}: requested a {} byte receive buffer, the kernel granted {} (raise net.core.rmem_max)", context,
        options_.receive_buffer_bytes, granted_receive_buffer_bytes_);
  }

  if (options_.kernel_timestamps) {
    set_int_option(fd_.get(), SOL_SOCKET, SO_TIMESTAMPNS, 1, context, "SO_TIMESTAMPNS");
  }
  // Cumulative kernel drop count with every datagram; not fatal where unsupported.
  const int one = 1;
  ::setsockopt(fd_.get(), SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one));

  if (::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    throw std::runtime_error(detail::errno_message(context + ": bind()", errno));
  }
  sockaddr_in bound{};
  socklen_t bound_length = sizeof(bound);
  if (::getsockname(fd_.get(), reinterpret_cast<sockaddr*>(&bound), &bound_length) != 0) {
    throw std::runtime_error(detail::errno_message(context + ": getsockname()", errno));
  }
  bound_port_ = ntohs(bound.sin_port);

  if (options_.multicast_group) {
    ip_mreq request{};
    request.imr_multiaddr = parse_ipv4(*options_.multicast_group, context + " multicast group");
    request.imr_interface = parse_ipv4(options_.multicast_interface_address, context + " multicast interface");
    if (::setsockopt(fd_.get(), IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof(request)) != 0) {
      throw std::runtime_error(detail::errno_message(
          context + ": joining multicast group " + *options_.multicast_group + " on " +
              options_.multicast_interface_address, errno));
    }
  }

  const std::size_t n = options_.max_batch > 0 ? options_.max_batch : 1;
  batch_->headers.resize(n);
  batch_->iovecs.resize(n);
  batch_->sources.resize(n);
  batch_->controls.resize(n);
}

UdpReceiver::UdpReceiver(UdpReceiver&&) noexcept = default;
UdpReceiver& UdpReceiver::operator=(UdpReceiver&&) noexcept = default;
UdpReceiver::~UdpReceiver() = default;

namespace {

void fill_from_message(const msghdr& message, const sockaddr_in& source, std::size_t received_length,
                       std::size_t buffer_size, bool expect_stamp, TransportCounters& counters,
                       ReceiveResult& result) {
  if (const auto drops = drop_count_from_cmsg(message)) counters.set_kernel_drops(*drops);
  if (const auto stamp = monotonic_from_timestamp_cmsg(message)) {
    result.receive_time = *stamp;
    result.kernel_timestamp = true;
  } else {
    result.receive_time = monotonic_now();
    result.kernel_timestamp = false;
    if (expect_stamp) counters.add_clock_fallback();
  }
  result.source_ipv4 = ntohl(source.sin_addr.s_addr);
  result.source_port = ntohs(source.sin_port);
  result.error_number = 0;
  // MSG_TRUNC in the flags argument makes recv*() return the datagram's real length.
  if ((message.msg_flags & MSG_TRUNC) != 0 || received_length > buffer_size) {
    result.status = ReceiveStatus::kTruncated;
    result.bytes = buffer_size;
    counters.add_truncated();
  } else {
    result.status = ReceiveStatus::kOk;
    result.bytes = received_length;
    counters.add_packet(received_length);
  }
}

void fill_error(int e, TransportCounters& counters, ReceiveResult& result) {
  result = ReceiveResult{};
  result.receive_time = monotonic_now();
  if (e == EINTR) {
    counters.add_interrupted();
    result.status = ReceiveStatus::kTimeout;
    return;
  }
  result.error_number = e;
  if (is_disconnect(e)) {
    counters.add_disconnect();
    result.status = ReceiveStatus::kDisconnected;
  } else {
    counters.add_os_error();
    result.status = ReceiveStatus::kError;
  }
}

}  // namespace

bool UdpReceiver::receive_one(std::span<std::byte> buffer, ReceiveResult& result) {
  sockaddr_in source{};
  iovec io{buffer.data(), buffer.size()};
  ControlBuffer control;
  msghdr message{};
  message.msg_name = &source;
  message.msg_namelen = sizeof(source);
  message.msg_iov = &io;
  message.msg_iovlen = 1;
  message.msg_control = control.bytes;
  message.msg_controllen = sizeof(control.bytes);
  const ssize_t n = ::recvmsg(fd_.get(), &message, MSG_DONTWAIT | MSG_TRUNC);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return false;
    fill_error(errno, *counters_, result);
    return true;
  }
  result = ReceiveResult{};
  fill_from_message(message, source, static_cast<std::size_t>(n), buffer.size(), options_.kernel_timestamps, *counters_, result);
  return true;
}

ReceiveResult UdpReceiver::receive_now(std::span<std::byte> buffer) {
  ReceiveResult result;
  if (!receive_one(buffer, result)) result.status = ReceiveStatus::kTimeout;
  return result;
}

ReceiveResult UdpReceiver::receive(std::span<std::byte> buffer, Duration timeout) {
  ReceiveResult result;
  // Try first: under load a datagram is usually queued and one syscall suffices.
  if (receive_one(buffer, result)) return result;
  pollfd p{fd_.get(), POLLIN, 0};
  const int ready = detail::poll_for(&p, 1, timeout);
  if (ready < 0) {
    fill_error(errno, *counters_, result);
    return result;
  }
  if (ready > 0 && receive_one(buffer, result)) return result;
  counters_->add_timeout();
  result = ReceiveResult{};
  result.status = ReceiveStatus::kTimeout;
  return result;
}

std::size_t UdpReceiver::receive_batch(std::span<const std::span<std::byte>> buffers,
                                       std::span<ReceiveResult> results, Duration timeout) {
  std::size_t n = buffers.size() < results.size() ? buffers.size() : results.size();
  if (n > batch_->headers.size()) n = batch_->headers.size();
  if (n == 0) return 0;
  for (std::size_t i = 0; i < n; ++i) {
    batch_->iovecs[i] = iovec{buffers[i].data(), buffers[i].size()};
    batch_->sources[i] = sockaddr_in{};
    msghdr& m = batch_->headers[i].msg_hdr;
    m = msghdr{};
    m.msg_name = &batch_->sources[i];
    m.msg_namelen = sizeof(sockaddr_in);
    m.msg_iov = &batch_->iovecs[i];
    m.msg_iovlen = 1;
    m.msg_control = batch_->controls[i].bytes;
    m.msg_controllen = sizeof(batch_->controls[i].bytes);
    batch_->headers[i].msg_len = 0;
  }
  int got = ::recvmmsg(fd_.get(), batch_->headers.data(), static_cast<unsigned>(n), MSG_DONTWAIT | MSG_TRUNC,
                       nullptr);
  if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
    pollfd p{fd_.get(), POLLIN, 0};
    const int ready = detail::poll_for(&p, 1, timeout);
    if (ready < 0) {
      fill_error(errno, *counters_, results[0]);
      return 0;
    }
    got = ready > 0 ? ::recvmmsg(fd_.get(), batch_->headers.data(), static_cast<unsigned>(n),
                                 MSG_DONTWAIT | MSG_TRUNC, nullptr)
                    : -1;
    if (ready == 0) errno = EAGAIN;
  }
  if (got < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      counters_->add_timeout();
      results[0] = ReceiveResult{};
      results[0].status = ReceiveStatus::kTimeout;
    } else {
      fill_error(errno, *counters_, results[0]);
    }
    return 0;
  }
  for (int i = 0; i < got; ++i) {
    const auto k = static_cast<std::size_t>(i);
    results[k] = ReceiveResult{};
    fill_from_message(batch_->headers[k].msg_hdr, batch_->sources[k], batch_->headers[k].msg_len,
                      buffers[k].size(), options_.kernel_timestamps, *counters_, results[k]);
  }
  return static_cast<std::size_t>(got);
}

}  // namespace cairn::drivers
