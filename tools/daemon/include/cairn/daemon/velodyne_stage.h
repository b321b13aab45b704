#pragma once
// Decoder stage of one Velodyne source: raw UDP payloads in (data and position streams), full sweeps
// out. Decodes with the calibration chosen by the profile's device (never by the packet's product byte,
// which old firmware misreports), gates ranges, assembles sweeps and hands them to mapping.
//
// Time: the packet's µs-past-the-hour counter is unwrapped (VelodyneTimeReconstructor) and mapped to
// host CLOCK_MONOTONIC through a DeviceClockModel fed with (device time, receive time) per data packet.
//
// Actuated mount (source.actuated_mount): points are placed in the base frame through the time-varying
// mount transform (ActuatedSweepAssembler), a sweep per `sweep_turns` actuator turns, with the angle
// from an ActuatorAngleModel fed by: constant_speed — θ = 2π·nominal_rate_hz·(t − t₀) from the first
// packet; gpio_index_pulse / can_encoder — the events of `angle_feed` (drained before each packet).
// Such sweeps carry T_base_sensor = identity.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/actuator_angle_feed.h"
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
  // Device clock → host clock.
  double clock_offset_ns = 0.0;
  double clock_drift_ppm = 0.0;
  std::uint64_t clock_resets = 0;
  std::uint64_t clock_outliers = 0;
  // Actuated mount only.
  bool actuated = false;
  std::uint64_t points_without_angle = 0;   // dropped: no actuator angle known for their time
  std::uint64_t angle_pulses_accepted = 0;
  std::uint64_t angle_pulses_rejected = 0;
  std::uint64_t angle_encoder_samples = 0;
  std::uint64_t angle_encoder_rejected = 0;
  double actuator_period_s = 0.0;
  std::uint64_t partial_sweeps_discarded = 0;  // open at the end of the stream and under 95 % of a sweep
};

enum class VelodyneErrorReason : std::uint8_t { kPositionPacket = 0, kUnexpectedSize, kDataPacket };
inline constexpr std::size_t kVelodyneErrorReasonCount = 3;
const char* to_string(VelodyneErrorReason reason);

class VelodyneStage : public Stage {
 public:
  VelodyneStage(const SourceOptions& source, std::uint32_t source_index, BoundedQueue& input, PacketPool& pool,
                ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
                bool back_pressure, const std::atomic<bool>& stop, ActuatorAngleFeed* angle_feed = nullptr);
  ~VelodyneStage() override;

  bool poll_once(StageMetrics& metrics) override;
  // End of stream. Actuated mount: the points waiting for the next index pulse are placed (extrapolated
  // angle) and their sweeps handed over. A static mount's last, partial turn is not handed over.
  void finish() override;

  LidarStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
