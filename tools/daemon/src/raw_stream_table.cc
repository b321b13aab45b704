#include "cairn/daemon/raw_stream_table.h"

#include <stdexcept>

namespace cairn::daemon {

StreamKind stream_kind_of(TransportKind transport, DeviceKind device) {
  switch (transport) {
    case TransportKind::kUdp: return StreamKind::kUdp;
    case TransportKind::kSerial: return StreamKind::kSerial;
    case TransportKind::kCan: return StreamKind::kCan;
    case TransportKind::kV4l2: return StreamKind::kCamera;
    case TransportKind::kGpio: return StreamKind::kGpio;
    case TransportKind::kReplayOnly:
      // Replay-only sources carry whatever their recording holds; text logs arrive as serial chunks.
      return device == DeviceKind::kCarmenLaserLog ? StreamKind::kSerial : StreamKind::kUdp;
  }
  return StreamKind::kUdp;
}

std::map<std::string, std::string> RawStream::channel_metadata(const RobotProfile& profile) const {
  const SourceOptions& source = profile.sources[source_index];
  std::map<std::string, std::string> m{
      {"source", source_name},
      {"stream", stream_name},
      {"device", to_string(source.device)},
      {"transport", to_string(source.transport)},
      {"stream_kind", to_string(kind)},
      {"profile", profile.name},
  };
  if (kind == StreamKind::kUdp && udp_port != 0) m["udp_port"] = std::to_string(udp_port);
  return m;
}

RawStreamTable::RawStreamTable(const RobotProfile& profile) {
  for (std::size_t s = 0; s < profile.sources.size(); ++s) {
    const SourceOptions& source = profile.sources[s];
    const StreamKind kind = stream_kind_of(source.transport, source.device);
    auto add = [&](const std::string& stream_name, std::uint16_t port) {
      if (streams_.size() >= UINT16_MAX) throw std::runtime_error("too many raw streams in profile");
      RawStream r;
      r.id = static_cast<std::uint16_t>(streams_.size());
      r.source_index = s;
      r.source_name = source.name;
      r.stream_name = stream_name;
      r.topic = "/" + source.name + "/" + stream_name;
      r.kind = kind;
      r.udp_port = port;
      r.message_encoding = std::string("cairn.raw.") + to_string(kind);
      streams_.push_back(std::move(r));
    };
    if (source.transport == TransportKind::kUdp) {
      for (const UdpStreamOptions& u : source.udp.streams) add(u.name, u.port);
    } else {
      add("data", 0);
    }
  }
}

std::optional<std::uint16_t> RawStreamTable::find_by_topic(const std::string& topic) const {
  for (const RawStream& r : streams_) {
    if (r.topic == topic) return r.id;
  }
  return std::nullopt;
}

std::optional<std::uint16_t> RawStreamTable::find_by_udp_port(std::uint16_t port) const {
  for (const RawStream& r : streams_) {
    if (r.kind == StreamKind::kUdp && r.udp_port == port) return r.id;
  }
  return std::nullopt;
}

std::vector<std::uint16_t> RawStreamTable::streams_of(std::size_t source_index) const {
  std::vector<std::uint16_t> ids;
  for (const RawStream& r : streams_) {
    if (r.source_index == source_index) ids.push_back(r.id);
  }
  return ids;
}

}  // namespace cairn::daemon
