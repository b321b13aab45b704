#pragma once
// The raw byte streams of a robot profile: one per UDP port of a source, one per serial line, CAN
// interface, camera or GPIO line. A stream id indexes this table everywhere (packet slots, recorder
// channels, replay). Recordings name a stream by its topic "/<source>/<stream>" and carry the source,
// stream, device and transport in the MCAP channel metadata so a replay can map it back.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/daemon/profile.h"

namespace cairn::daemon {

struct RawStream {
  std::uint16_t id = 0;
  std::size_t source_index = 0;  // into RobotProfile::sources
  std::string source_name;
  std::string stream_name;
  std::string topic;             // "/<source>/<stream>"
  StreamKind kind = StreamKind::kUdp;
  std::uint16_t udp_port = 0;    // UDP streams only
  std::string message_encoding;  // "cairn.raw.udp", ...

  std::map<std::string, std::string> channel_metadata(const RobotProfile& profile) const;
};

class RawStreamTable {
 public:
  explicit RawStreamTable(const RobotProfile& profile);

  const std::vector<RawStream>& streams() const { return streams_; }
  const RawStream& operator[](std::uint16_t id) const { return streams_[id]; }
  std::optional<std::uint16_t> find_by_topic(const std::string& topic) const;
  // The UDP stream bound to `port`, if any.
  std::optional<std::uint16_t> find_by_udp_port(std::uint16_t port) const;
  // Streams of one source, in profile order.
  std::vector<std::uint16_t> streams_of(std::size_t source_index) const;

 private:
  std::vector<RawStream> streams_;
};

StreamKind stream_kind_of(TransportKind transport, DeviceKind device);

}  // namespace cairn::daemon
