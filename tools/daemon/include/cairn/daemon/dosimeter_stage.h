#pragma once
// Decoder stage of one safecast_bgeigie source: serial read() chunks in, dose-rate readings out (one
// log line every 5 s; bgeigie_stream_parser.h). Each reading is stamped with the host receive time of
// the chunk that completed its line; the dose rate is the device's 60 s CPM through the LND 7317
// calibration (334 CPM per µSv/h). The stage keeps the latest and the highest valid reading for the
// status and summary; lines that do not parse are counted (the first reason kept), never fatal.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct DosimeterStageStats {
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;
  std::uint64_t lines = 0;
  std::uint64_t readings = 0;
  std::uint64_t valid_readings = 0;  // with the CPM valid flag (the device's first minute is not)
  std::uint64_t decode_errors = 0;   // lines that did not parse, overlong ones included
  std::uint64_t overlong_lines = 0;
  double last_dose_rate_usv_h = 0.0;  // newest valid reading; 0 before
  double max_dose_rate_usv_h = 0.0;
  std::uint32_t last_cpm = 0;
  std::string last_error;             // of the newest rejected line
};

class DosimeterStage : public Stage {
 public:
  // `frames_decoded` (e.g. SourceCounters::frames): incremented per reading, for the health monitor.
  DosimeterStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                 std::atomic<std::uint64_t>* frames_decoded = nullptr);
  ~DosimeterStage() override;

  bool poll_once(StageMetrics& metrics) override;
  DosimeterStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
