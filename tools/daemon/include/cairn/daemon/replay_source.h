#pragma once
// Replays a cairn raw recording (MCAP) into the same fan-outs that live device sources feed, so the
// decoders and stages cannot tell the difference. One thread for all recorded streams, in log-time
// order (indexed read when the file has a summary, file order for a truncated recording).
//
// Pacing: `rate` > 0 replays at that multiple of recorded time and applies each queue's overflow policy
// like live data; `rate` == 0 (max speed) applies back-pressure instead (nothing is dropped). In
// lockstep mode every packet is handed over and the pipeline drained (`wait_drained`) before the next,
// which makes the run reproducible bit for bit.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cairn/core/mcap_reader.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/stage_metrics.h"

namespace cairn::daemon {

struct ReplayOptions {
  double rate = 1.0;  // 0 = as fast as possible
  bool lockstep = false;
};

struct ReplayStats {
  std::uint64_t messages = 0;
  std::uint64_t skipped_unknown_channel = 0;
  std::uint64_t truncated_to_slot = 0;
  bool file_truncated = false;
  std::string read_error;
  Time first_log_time;
  Time last_log_time;
};

class ReplaySource {
 public:
  // Throws std::runtime_error when the file cannot be read. `fanouts`/`counters` are indexed by source.
  ReplaySource(const std::filesystem::path& path, const RawStreamTable& streams, std::vector<RawPacketFanout*> fanouts,
               std::vector<SourceCounters*> counters, ReplayOptions options, std::function<void()> wait_drained);
  ~ReplaySource();

  void start(const std::atomic<bool>& stop);
  void join();
  bool finished() const { return finished_.load(); }
  StageMetrics& metrics() { return metrics_; }
  // Valid after finished().
  const ReplayStats& stats() const { return stats_; }
  // Recorded topics that this profile has no stream for.
  const std::vector<std::string>& unknown_topics() const { return unknown_topics_; }

 private:
  void run(const std::atomic<bool>& stop);
  bool deliver(const McapMessageView& message, const std::atomic<bool>& stop);

  McapReader reader_;
  const RawStreamTable& streams_;
  std::vector<RawPacketFanout*> fanouts_;
  std::vector<SourceCounters*> counters_;
  ReplayOptions options_;
  std::function<void()> wait_drained_;
  std::map<std::uint16_t, std::uint16_t> stream_of_channel_;
  std::vector<std::string> unknown_topics_;
  StageMetrics metrics_{"replay"};
  ReplayStats stats_;
  std::atomic<bool> finished_{false};
  Time wall_start_;
  std::thread thread_;
};

}  // namespace cairn::daemon
