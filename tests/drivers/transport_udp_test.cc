// The replacement operator new/delete below pair malloc with free, which GCC 12 misreads as a
// mismatched new/delete once they are inlined into library code.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <array>
#include <optional>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/transport/udp_receiver.h"
#include "cairn/drivers/transport/udp_receiver_set.h"

// Counts heap allocations so a test can check that the receive path makes none.
namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cairn::drivers {
namespace {

constexpr Duration kWait = Duration::milliseconds(500);

// A loopback sender; one socket per test so the source port is stable.
class Sender {
 public:
  Sender() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)), 0);
    socklen_t length = sizeof(local);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &length);
    port_ = ntohs(local.sin_port);
  }
  ~Sender() { ::close(fd_); }
  Sender(const Sender&) = delete;
  Sender& operator=(const Sender&) = delete;

  void send(std::uint16_t port, const std::string& payload, const char* address = "127.0.0.1") {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    ::inet_pton(AF_INET, address, &to.sin_addr);
    ASSERT_EQ(::sendto(fd_, payload.data(), payload.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)),
              static_cast<ssize_t>(payload.size()));
  }
  int fd() const { return fd_; }
  std::uint16_t port() const { return port_; }

 private:
  int fd_;
  std::uint16_t port_ = 0;
};

UdpReceiverOptions loopback_options() {
  UdpReceiverOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  options.receive_buffer_bytes = 256 * 1024;
  return options;
}

std::string as_string(std::span<const std::byte> bytes) {
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

TEST(UdpReceiver, ReceivesDatagramIntoCallerBufferWithMonotonicKernelTimestamp) {
  UdpReceiver receiver(loopback_options());
  ASSERT_NE(receiver.bound_port(), 0);
  Sender sender;
  const Time before = monotonic_now();
  sender.send(receiver.bound_port(), "velodyne-packet");
  std::array<std::byte, 2048> buffer{};
  const ReceiveResult r = receiver.receive(buffer, kWait);
  const Time after = monotonic_now();
  ASSERT_EQ(r.status, ReceiveStatus::kOk);
  EXPECT_EQ(as_string(std::span(buffer).first(r.bytes)), "velodyne-packet");
  EXPECT_TRUE(r.kernel_timestamp);
  // The converted kernel stamp lies between the send and the end of the receive call (1 ms slack for
  // the two-clock sampling).
  EXPECT_GE(r.receive_time, before - Duration::milliseconds(1));
  EXPECT_LE(r.receive_time, after + Duration::milliseconds(1));
  const auto counts = receiver.counters();
  EXPECT_EQ(counts.packets, 1U);
  EXPECT_EQ(counts.bytes, 15U);
  EXPECT_EQ(counts.clock_fallbacks, 0U);
}

TEST(UdpReceiver, StampsAfterReceiveWhenKernelTimestampsAreOff) {
  auto options = loopback_options();
  options.kernel_timestamps = false;
  UdpReceiver receiver(options);
  Sender sender;
  sender.send(receiver.bound_port(), "x");
  std::array<std::byte, 16> buffer{};
  const Time before = monotonic_now();
  const ReceiveResult r = receiver.receive(buffer, kWait);
  ASSERT_EQ(r.status, ReceiveStatus::kOk);
  EXPECT_FALSE(r.kernel_timestamp);
  EXPECT_GE(r.receive_time, before);
}

TEST(UdpReceiver, ReportsSenderAddressAndPort) {
  UdpReceiver receiver(loopback_options());
  Sender sender;
  sender.send(receiver.bound_port(), "abc");
  std::array<std::byte, 16> buffer{};
  const ReceiveResult r = receiver.receive(buffer, kWait);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.source_ipv4, 0x7F000001U);
  EXPECT_EQ(r.source_port, sender.port());
}

TEST(UdpReceiver, ReturnsTimeoutWithZeroBytesWhenNothingArrives) {
  UdpReceiver receiver(loopback_options());
  std::array<std::byte, 16> buffer{};
  const Time start = monotonic_now();
  const ReceiveResult r = receiver.receive(buffer, Duration::milliseconds(30));
  const Duration waited = monotonic_now() - start;
  EXPECT_TRUE(r.timed_out());
  EXPECT_EQ(r.bytes, 0U);
  EXPECT_GE(waited, Duration::milliseconds(25));
  EXPECT_LT(waited, Duration::milliseconds(1000));
  EXPECT_EQ(receiver.counters().timeouts, 1U);
}

TEST(UdpReceiver, ReportsTruncationWhenDatagramExceedsBuffer) {
  UdpReceiver receiver(loopback_options());
  Sender sender;
  sender.send(receiver.bound_port(), "0123456789");
  std::array<std::byte, 4> buffer{};
  const ReceiveResult r = receiver.receive(buffer, kWait);
  EXPECT_EQ(r.status, ReceiveStatus::kTruncated);
  EXPECT_EQ(r.bytes, 4U);
  EXPECT_EQ(as_string(buffer), "0123");
  EXPECT_EQ(receiver.counters().truncated, 1U);
  EXPECT_EQ(receiver.counters().packets, 0U);
}

TEST(UdpReceiver, ReportsGrantedReceiveBufferSize) {
  UdpReceiver receiver(loopback_options());
  // Linux doubles the request for bookkeeping and caps it at rmem_max; either way it is non-zero.
  EXPECT_GT(receiver.granted_receive_buffer_bytes(), 0);
}

TEST(UdpReceiver, RejectsMalformedBindAddressNamingIt) {
  auto options = loopback_options();
  options.bind_address = "10.0.0.300";
  try {
    UdpReceiver receiver(options);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("10.0.0.300"), std::string::npos) << e.what();
  }
}

TEST(UdpReceiver, BindFailureNamesAddressAndPort) {
  auto options = loopback_options();
  options.bind_address = "192.0.2.1";  // TEST-NET-1, not a local address
  options.port = 2368;
  try {
    UdpReceiver receiver(options);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("192.0.2.1:2368"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bind"), std::string::npos) << e.what();
  }
}

TEST(UdpReceiver, BatchReceivesEveryQueuedDatagramInOneCall) {
  UdpReceiver receiver(loopback_options());
  Sender sender;
  for (int i = 0; i < 5; ++i) sender.send(receiver.bound_port(), "packet-" + std::to_string(i));
  std::vector<std::array<std::byte, 64>> storage(8);
  std::vector<std::span<std::byte>> buffers;
  for (auto& s : storage) buffers.emplace_back(s);
  std::vector<ReceiveResult> results(8);
  const std::size_t n = receiver.receive_batch(buffers, results, kWait);
  ASSERT_EQ(n, 5U);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(results[i].ok());
    EXPECT_EQ(as_string(std::span(storage[i]).first(results[i].bytes)), "packet-" + std::to_string(i));
    EXPECT_TRUE(results[i].kernel_timestamp);
  }
  EXPECT_LE(results[0].receive_time, results[4].receive_time);
  EXPECT_EQ(receiver.counters().packets, 5U);
}

TEST(UdpReceiver, BatchReportsTimeoutInFirstResult) {
  UdpReceiver receiver(loopback_options());
  std::array<std::byte, 64> storage{};
  std::array<std::span<std::byte>, 1> buffers{std::span<std::byte>(storage)};
  std::array<ReceiveResult, 1> results{};
  results[0].status = ReceiveStatus::kOk;
  EXPECT_EQ(receiver.receive_batch(buffers, results, Duration::milliseconds(10)), 0U);
  EXPECT_TRUE(results[0].timed_out());
}

TEST(UdpReceiver, BatchKeepsTruncatedDatagramApartFromWholeOnes) {
  UdpReceiver receiver(loopback_options());
  Sender sender;
  sender.send(receiver.bound_port(), "short");
  sender.send(receiver.bound_port(), "much-too-long-for-the-buffer");
  std::vector<std::array<std::byte, 8>> storage(2);
  std::vector<std::span<std::byte>> buffers{storage[0], storage[1]};
  std::vector<ReceiveResult> results(2);
  ASSERT_EQ(receiver.receive_batch(buffers, results, kWait), 2U);
  EXPECT_EQ(results[0].status, ReceiveStatus::kOk);
  EXPECT_EQ(results[1].status, ReceiveStatus::kTruncated);
  EXPECT_EQ(results[1].bytes, 8U);
}

TEST(UdpReceiver, ReceivesMulticastOnLoopbackWhenRouted) {
  auto options = loopback_options();
  options.bind_address = "0.0.0.0";
  options.multicast_group = "239.255.42.99";
  options.multicast_interface_address = "127.0.0.1";
  std::optional<UdpReceiver> receiver;
  try {
    receiver.emplace(options);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "cannot join a multicast group on lo here (run under tests/netns-run): " << e.what();
  }
  Sender sender;
  in_addr interface{};
  ::inet_pton(AF_INET, "127.0.0.1", &interface);
  ASSERT_EQ(::setsockopt(sender.fd(), IPPROTO_IP, IP_MULTICAST_IF, &interface, sizeof(interface)), 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(receiver->bound_port());
  ::inet_pton(AF_INET, "239.255.42.99", &to.sin_addr);
  if (::sendto(sender.fd(), "mc", 2, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to)) != 2) {
    GTEST_SKIP() << "no multicast route via lo here (run under tests/netns-run): " << std::strerror(errno);
  }
  std::array<std::byte, 16> buffer{};
  const ReceiveResult r = receiver->receive(buffer, kWait);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(as_string(std::span(buffer).first(r.bytes)), "mc");
}

TEST(UdpReceiver, ReceivesWithoutHeapAllocation) {
  UdpReceiver receiver(loopback_options());
  Sender sender;
  for (int i = 0; i < 20; ++i) sender.send(receiver.bound_port(), "0123456789");
  std::array<std::byte, 4> small{};
  std::array<std::byte, 64> buffer{};
  std::array<ReceiveResult, 4> results{};
  std::array<std::span<std::byte>, 4> buffers{buffer, buffer, buffer, buffer};
  std::size_t ok = 0;
  const std::uint64_t before = g_allocations.load();
  for (int i = 0; i < 10; ++i) ok += receiver.receive(buffer, kWait).ok() ? 1 : 0;
  ok += receiver.receive(small, kWait).status == ReceiveStatus::kTruncated ? 1 : 0;
  ok += receiver.receive_batch(buffers, results, kWait);
  while (receiver.receive(buffer, Duration::milliseconds(1)).ok()) ++ok;  // ends with a timeout
  const std::uint64_t during = g_allocations.load() - before;
  EXPECT_EQ(ok, 20U);
  EXPECT_EQ(during, 0U);
}

std::vector<UdpReceiver> make_receivers(std::size_t n) {
  std::vector<UdpReceiver> receivers;
  for (std::size_t i = 0; i < n; ++i) receivers.emplace_back(loopback_options());
  return receivers;
}

TEST(UdpReceiverSet, ReportsWhichStreamEachDatagramCameFrom) {
  UdpReceiverSet set(make_receivers(3));
  Sender sender;
  sender.send(set.receiver(1).bound_port(), "to-1");
  sender.send(set.receiver(2).bound_port(), "to-2");
  std::array<std::byte, 64> buffer{};
  std::vector<std::pair<std::size_t, std::string>> got;
  for (int i = 0; i < 2; ++i) {
    const ReceiveResult r = set.receive(buffer, kWait);
    ASSERT_TRUE(r.ok());
    got.emplace_back(r.stream_index, as_string(std::span(buffer).first(r.bytes)));
  }
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got[0], (std::pair<std::size_t, std::string>{1, "to-1"}));
  EXPECT_EQ(got[1], (std::pair<std::size_t, std::string>{2, "to-2"}));
  EXPECT_TRUE(set.receive(buffer, Duration::milliseconds(10)).timed_out());
}

TEST(UdpReceiverSet, FloodedPortDoesNotStarveTheOthers) {
  UdpReceiverSet set(make_receivers(3));
  Sender sender;
  for (int i = 0; i < 50; ++i) sender.send(set.receiver(0).bound_port(), "flood");
  sender.send(set.receiver(2).bound_port(), "rare");
  std::array<std::byte, 64> buffer{};
  // Both sockets are readable at the first poll, so round-robin serves stream 2 within two calls.
  bool saw_rare = false;
  for (int i = 0; i < 2; ++i) {
    const ReceiveResult r = set.receive(buffer, kWait);
    ASSERT_TRUE(r.ok());
    saw_rare = saw_rare || r.stream_index == 2;
  }
  EXPECT_TRUE(saw_rare);
  int remaining = 0;
  while (set.receive(buffer, Duration::milliseconds(10)).ok()) ++remaining;
  EXPECT_EQ(remaining, 49);
  EXPECT_EQ(set.receiver(0).counters().packets, 50U);
  EXPECT_EQ(set.receiver(2).counters().packets, 1U);
}

TEST(UdpReceiverSet, TimesOutWhenNoSocketIsReadable) {
  UdpReceiverSet set(make_receivers(2));
  std::array<std::byte, 64> buffer{};
  const Time start = monotonic_now();
  EXPECT_TRUE(set.receive(buffer, Duration::milliseconds(20)).timed_out());
  EXPECT_GE(monotonic_now() - start, Duration::milliseconds(15));
}

TEST(UdpReceiverSet, RejectsEmptySet) {
  EXPECT_THROW(UdpReceiverSet(std::vector<UdpReceiver>{}), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::drivers
