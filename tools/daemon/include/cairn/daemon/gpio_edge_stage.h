#pragma once
// Decoder stage of one GPIO source: recorded edge records (drivers/gpio/gpio_edge_record.h) in, index
// pulses out to the ActuatorAngleFeed of the actuated mount that names this source as its
// index_source. Only edges in the configured direction (gpio.edge: rising | falling | both) count as
// pulses. Malformed records are counted per reason, never fatal.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/actuator_angle_feed.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct GpioEdgeStageStats {
  std::uint64_t records = 0;
  std::uint64_t pulses = 0;           // handed to the angle feed
  std::uint64_t other_direction = 0;  // edges of the direction not configured
  std::uint64_t feed_overflows = 0;   // the lidar stage did not drain the feed in time
  std::uint64_t decode_errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
};

class GpioEdgeStage : public Stage {
 public:
  // `feed` may be null (the source is only recorded and counted).
  GpioEdgeStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool, ActuatorAngleFeed* feed);
  ~GpioEdgeStage() override;

  bool poll_once(StageMetrics& metrics) override;
  GpioEdgeStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
