#pragma once
// Writes a cairn raw recording: an MCAP file with one channel per raw stream of a robot profile
// (RawStreamTable), the profile's YAML and run facts as metadata, and raw device bytes as messages
// whose log time is the receive time. Used by the recorder stage, `cairn import` and `cairn simulate`,
// so every recording has the same layout. Not thread-safe: one writer thread.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "cairn/core/mcap_writer.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_stream_table.h"

namespace cairn::daemon {

class RawRecordingWriter {
 public:
  // Throws std::runtime_error when the file cannot be created. `deterministic`: no wall-clock metadata
  // and chunks closed by size only (lockstep replays, imports, simulations).
  RawRecordingWriter(const std::filesystem::path& path, const RobotProfile& profile, const RawStreamTable& streams,
                     bool deterministic);

  bool write(std::uint16_t stream_id, Time receive_time, std::span<const std::byte> bytes);
  // The UDP stream of the profile bound to `port`, if any.
  std::optional<std::uint16_t> stream_for_udp_port(std::uint16_t port) const;
  McapWriter& mcap() { return *writer_; }
  void close() { writer_->close(); }

 private:
  std::unique_ptr<McapWriter> writer_;
  const RawStreamTable& streams_;
  std::vector<std::uint16_t> channel_of_stream_;
};

}  // namespace cairn::daemon
