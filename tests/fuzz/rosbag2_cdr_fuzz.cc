// libFuzzer target: the rosbag2 CDR message parsers (velodyne_msgs/VelodyneScan, ouster PacketMsg)
// must never crash or read out of bounds on arbitrary bytes, and every span they return lies inside
// the input.

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/rosbag2/cdr_messages.h"

namespace {
bool inside(std::span<const std::byte> outer, std::span<const std::byte> inner) {
  return inner.empty() || (inner.data() >= outer.data() && inner.data() + inner.size() <= outer.data() + outer.size());
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  if (auto scan = parse_velodyne_scan_cdr(bytes); scan.ok()) {
    for (const VelodyneScanPacket& p : scan->packets) {
      if (p.data.size() != kVelodyneScanPacketBytes || !inside(bytes, p.data)) __builtin_trap();
    }
  }
  if (auto buf = parse_ouster_packet_msg_cdr(bytes); buf.ok()) {
    if (!inside(bytes, *buf)) __builtin_trap();
  }
  return 0;
}
