#pragma once
// Records every raw device byte stream, with receive times, into one MCAP file: one channel per raw
// stream (see RawStreamTable), the message log time being the receive time. Chunks are closed by size
// or by age (RecordingOptions::chunk_max_duration_s) so a SIGKILLed daemon loses at most that much.
// In deterministic mode (lockstep replay) chunks close by size only and no wall-clock metadata is
// written, so two runs produce the same bytes.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct RecorderInput {
  BoundedQueue* queue = nullptr;
  PacketPool* pool = nullptr;
};

struct RecorderStats {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t chunks = 0;
};

class RecorderStage : public Stage {
 public:
  // Throws std::runtime_error when the file cannot be created.
  RecorderStage(const std::filesystem::path& path, const RobotProfile& profile, const RawStreamTable& streams,
                std::vector<RecorderInput> inputs, bool deterministic);

  bool poll_once(StageMetrics& metrics) override;
  void on_idle(Time now) override;
  void finish() override;

  // Safe from any thread (relaxed counters).
  RecorderStats stats() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<RawRecordingWriter> writer_;
  std::vector<RecorderInput> inputs_;
  std::size_t next_input_ = 0;
  std::atomic<std::uint64_t> messages_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<std::uint64_t> chunks_{0};
};

}  // namespace cairn::daemon
