#pragma once
// Decoder stage of one Velodyne source: raw UDP payloads in (data and position streams), full sweeps
// out. Decodes with the calibration chosen by the profile's device (never by the packet's product byte,
// which old firmware misreports), gates ranges, assembles sweeps and hands them to mapping.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct LidarStageStats {
  std::uint64_t packets = 0;
  std::uint64_t position_packets = 0;
  std::uint64_t points = 0;           // decoded, before range gating
  std::uint64_t points_kept = 0;      // in [min_range_m, max_range_m]
  std::uint64_t sweeps = 0;
  std::uint64_t sweeps_dropped = 0;   // no free sweep buffer or mapping queue full
  std::uint64_t decode_errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
  std::uint32_t last_return_mode = 0;  // packet byte 1204
  std::uint32_t last_product_id = 0;   // packet byte 1205
};

class VelodyneStage : public Stage {
 public:
  VelodyneStage(const SourceOptions& source, std::uint32_t source_index, BoundedQueue& input, PacketPool& pool,
                ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
                bool back_pressure, const std::atomic<bool>& stop);
  ~VelodyneStage() override;

  bool poll_once(StageMetrics& metrics) override;

  LidarStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
