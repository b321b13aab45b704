#include "cairn/daemon/raw_recording_writer.h"

#include <fstream>
#include <sstream>

namespace cairn::daemon {
namespace {
McapCompression compression_of(const std::string& name) {
  if (name == "lz4") return McapCompression::kLz4;
  if (name == "none") return McapCompression::kNone;
  return McapCompression::kZstd;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

RawRecordingWriter::RawRecordingWriter(const std::filesystem::path& path, const RobotProfile& profile,
                                       const RawStreamTable& streams, bool deterministic)
    : streams_(streams) {
  McapWriterOptions options;
  options.profile = "cairn.raw";
  options.library = "cairn " CAIRN_VERSION;
  options.compression = compression_of(profile.recording.compression);
  options.chunk_size_bytes = profile.recording.chunk_size_bytes;
  // Deterministic writers must not depend on the wall clock; SIGKILL safety does not matter there.
  options.chunk_max_duration =
      deterministic ? Duration::seconds(1e9) : Duration::seconds(profile.recording.chunk_max_duration_s);
  writer_ = std::make_unique<McapWriter>(path, options);

  std::map<std::string, std::string> run{{"profile", profile.name}, {"base_frame", profile.base_frame}};
  if (!deterministic) run["started_realtime_ns"] = std::to_string(realtime_now().ns());
  writer_->add_metadata("cairn.run", run);
  if (!profile.source_file.empty()) {
    writer_->add_metadata("cairn.profile", {{"name", profile.name}, {"yaml", read_text(profile.source_file)}});
  }
  for (const RawStream& stream : streams.streams()) {
    channel_of_stream_.push_back(
        writer_->add_channel(stream.topic, stream.message_encoding, 0, stream.channel_metadata(profile)));
  }
}

bool RawRecordingWriter::write(std::uint16_t stream_id, Time receive_time, std::span<const std::byte> bytes) {
  if (stream_id >= channel_of_stream_.size()) return false;
  return writer_->write(channel_of_stream_[stream_id], receive_time, receive_time, bytes);
}

std::optional<std::uint16_t> RawRecordingWriter::stream_for_udp_port(std::uint16_t port) const {
  return streams_.find_by_udp_port(port);
}

}  // namespace cairn::daemon
