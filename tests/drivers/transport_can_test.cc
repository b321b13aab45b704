#include <linux/can.h>
#include <net/if.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/transport/can_socket.h"

namespace cairn::drivers {
namespace {

std::string exception_message(const CanSocketOptions& options) {
  try {
    CanSocket socket(options);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(CanSocket, UnknownInterfaceIsAClearErrorNamingIt) {
  CanSocketOptions options;
  options.interface_name = "cairncan9";
  const std::string what = exception_message(options);
  ASSERT_FALSE(what.empty()) << "opening a missing interface must throw";
  EXPECT_NE(what.find("'cairncan9'"), std::string::npos) << what;
  EXPECT_NE(what.find("does not exist"), std::string::npos) << what;
}

TEST(CanSocket, OverlongInterfaceNameIsRejectedNamingIt) {
  CanSocketOptions options;
  options.interface_name = "a-name-longer-than-ifnamsiz";
  const std::string what = exception_message(options);
  ASSERT_FALSE(what.empty());
  EXPECT_NE(what.find(options.interface_name), std::string::npos) << what;
}

TEST(CanSocket, NonCanInterfaceIsRefusedNamingIt) {
  // lo exists everywhere but is not a CAN device: either SocketCAN is missing (socket() fails) or
  // bind() refuses the non-CAN device; both must name the interface.
  CanSocketOptions options;
  options.interface_name = "lo";
  const std::string what = exception_message(options);
  ASSERT_FALSE(what.empty());
  EXPECT_NE(what.find("'lo'"), std::string::npos) << what;
}

// A virtual CAN bus for the loopback test: an existing vcan0, or (as root) a temporary vcan interface
// removed again afterwards. Skips with the reason when neither is possible (no vcan module, no root).
class VirtualCanBus {
 public:
  VirtualCanBus() {
    const char* preset = std::getenv("CAIRN_TEST_CAN_INTERFACE");
    const std::string existing = preset != nullptr ? preset : "vcan0";
    if (::if_nametoindex(existing.c_str()) != 0) {
      name_ = existing;
      return;
    }
    if (::geteuid() != 0) {
      reason_ = "no " + existing + " interface and not root (cannot create a vcan interface)";
      return;
    }
    const std::string candidate = "cairnvc" + std::to_string(::getpid() % 100000);
    const std::string add = "ip link add dev " + candidate + " type vcan 2>/dev/null && ip link set up " + candidate;
    if (std::system(add.c_str()) != 0) {
      reason_ = "cannot create a vcan interface here (vcan kernel module unavailable?)";
      return;
    }
    name_ = candidate;
    created_ = true;
  }
  ~VirtualCanBus() {
    if (created_) {
      const std::string del = "ip link del dev " + *name_;
      if (std::system(del.c_str()) != 0) ADD_FAILURE() << "could not remove " << *name_;
    }
  }
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;

  const std::optional<std::string>& name() const { return name_; }
  const std::string& reason() const { return reason_; }

 private:
  std::optional<std::string> name_;
  std::string reason_;
  bool created_ = false;
};

TEST(CanSocket, LoopbackFrameArrivesWithMonotonicTimestampOnVirtualBus) {
  VirtualCanBus bus;
  if (!bus.name()) GTEST_SKIP() << bus.reason();
  CanSocketOptions options;
  options.interface_name = *bus.name();
  std::optional<CanSocket> receiver;
  std::optional<CanSocket> sender;
  try {
    receiver.emplace(options);
    sender.emplace(options);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "SocketCAN unusable here: " << e.what();
  }

  can_frame frame{};
  frame.can_id = 0x181;  // CANopen TPDO1 of node 1
  frame.len = 4;
  const std::array<std::uint8_t, 4> payload{0x10, 0x20, 0x30, 0x40};
  std::memcpy(frame.data, payload.data(), payload.size());
  const Time before = monotonic_now();
  const ReceiveResult sent = sender->send(std::as_bytes(std::span(&frame, 1)));
  ASSERT_TRUE(sent.ok()) << std::strerror(sent.error_number);

  std::array<std::byte, kCanFdFrameBytes> buffer{};
  const ReceiveResult r = receiver->receive(buffer, Duration::milliseconds(500));
  ASSERT_EQ(r.status, ReceiveStatus::kOk) << to_string(r.status);
  ASSERT_EQ(r.bytes, kCanFrameBytes);
  can_frame got{};
  std::memcpy(&got, buffer.data(), sizeof(got));
  EXPECT_EQ(got.can_id, 0x181U);
  EXPECT_EQ(got.len, 4U);
  EXPECT_EQ(std::memcmp(got.data, payload.data(), payload.size()), 0);
  EXPECT_TRUE(r.kernel_timestamp);
  EXPECT_GE(r.receive_time, before - Duration::milliseconds(1));
  EXPECT_LE(r.receive_time, monotonic_now() + Duration::milliseconds(1));
  EXPECT_EQ(receiver->counters().packets, 1U);

  EXPECT_TRUE(receiver->receive(buffer, Duration::milliseconds(20)).timed_out());
}

TEST(CanSocket, FilterDropsFramesOfOtherIdsOnVirtualBus) {
  VirtualCanBus bus;
  if (!bus.name()) GTEST_SKIP() << bus.reason();
  CanSocketOptions options;
  options.interface_name = *bus.name();
  CanSocketOptions filtered = options;
  filtered.filters.push_back(CanIdFilter{0x181, CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK});
  std::optional<CanSocket> receiver;
  std::optional<CanSocket> sender;
  try {
    receiver.emplace(filtered);
    sender.emplace(options);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "SocketCAN unusable here: " << e.what();
  }
  can_frame other{};
  other.can_id = 0x282;
  can_frame wanted{};
  wanted.can_id = 0x181;
  ASSERT_TRUE(sender->send(std::as_bytes(std::span(&other, 1))).ok());
  ASSERT_TRUE(sender->send(std::as_bytes(std::span(&wanted, 1))).ok());
  std::array<std::byte, kCanFrameBytes> buffer{};
  const ReceiveResult r = receiver->receive(buffer, Duration::milliseconds(500));
  ASSERT_TRUE(r.ok());
  std::uint32_t id = 0;
  std::memcpy(&id, buffer.data(), sizeof(id));
  EXPECT_EQ(id, 0x181U);
  EXPECT_TRUE(receiver->receive(buffer, Duration::milliseconds(20)).timed_out());
}

}  // namespace
}  // namespace cairn::drivers
