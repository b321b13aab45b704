#pragma once
// Decoder stage of one TI mmWave radar source: data-UART read() chunks in, RadarDetections out (one per
// output frame). The stream parser reassembles frames across chunks, resynchronises on the magic word
// and stamps each frame with the estimated arrival of its first byte (the UART carries no device time).
// Rejected frames are counted per TiMmwaveFrameStatus (fixed enum, atomics).

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/measurements.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/measurement_queue.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct RadarStageStats {
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;
  std::uint64_t detections = 0;
  std::uint64_t frames_lost = 0;       // output queue could not take them
  std::uint64_t garbage_bytes = 0;
  std::uint64_t truncated_frames = 0;  // counted as errors too
  std::uint64_t missed_frames = 0;     // frame-number gaps (frames the device sent, we never saw)
  std::uint64_t decode_errors = 0;     // rejected + truncated frames
  std::map<std::string, std::uint64_t> errors_by_reason;
};

class TiMmwaveRadarStage : public Stage {
 public:
  // `frames_decoded` (optional, e.g. SourceCounters::frames): incremented per frame the parser
  // delivers, for the health monitor's rate of this serial source.
  TiMmwaveRadarStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                     MeasurementQueue<Stamped<RadarDetections>>& output, bool back_pressure,
                     const std::atomic<bool>& stop, std::atomic<std::uint64_t>* frames_decoded = nullptr);
  ~TiMmwaveRadarStage() override;

  bool poll_once(StageMetrics& metrics) override;
  RadarStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
