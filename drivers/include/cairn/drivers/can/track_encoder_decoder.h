#pragma once
// Turns CAN frames (wire bytes from CanSocket or CandumpLogSource) into TrackEncoderSamples according
// to a TrackEncoderConfig. A sample is emitted when both tracks have delivered a velocity since the
// previous sample; its receive_time is the arrival of the later half. With the CANopen preset:
//  * a SYNC frame (0x080) opens a new cycle: values from an incomplete previous cycle are dropped
//    (counted as unpaired), and with sync_timestamps the sample's device_time is the SYNC's arrival
//    (synchronous PDO values are sampled at SYNC, protocols.md §4.7);
//  * heartbeats (0x700 + N) feed a CanopenHeartbeatMonitor; call update(now) each cycle for timeouts.
// Positions (when configured) are read from their frames whenever those arrive; a sample carries the
// latest unwrapped ticks of each side.
//
// Malformed input (bad wire size, a configured frame too short for its signal) returns an Error with the
// reason and is counted; frames that carry none of the configured signals are counted as ignored and
// return nullopt. Never throws after construction. Not thread-safe.

#include <cstdint>
#include <optional>
#include <span>

#include "cairn/core/measurements.h"
#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/can_signal.h"
#include "cairn/drivers/can/canopen_heartbeat_monitor.h"
#include "cairn/drivers/can/track_encoder_config.h"

namespace cairn::drivers {

struct TrackEncoderDecoderStats {
  std::uint64_t frames = 0;            // frames offered
  std::uint64_t signal_frames = 0;     // frames carrying at least one configured signal
  std::uint64_t sync_frames = 0;
  std::uint64_t heartbeat_frames = 0;  // of supervised nodes
  std::uint64_t ignored_frames = 0;    // none of the above (other traffic on the bus)
  std::uint64_t error_frames = 0;      // CAN_ERR_FLAG frames from the driver
  std::uint64_t rejected_wire = 0;     // wire bytes that are no valid struct can_frame / canfd_frame
  std::uint64_t rejected_short = 0;    // configured frame shorter than its signal
  std::uint64_t unpaired = 0;          // a half overwritten or dropped before its partner arrived
  std::uint64_t samples = 0;
};

class TrackEncoderDecoder {
 public:
  // Throws std::invalid_argument for an invalid signal spec. `start` begins heartbeat supervision.
  explicit TrackEncoderDecoder(const TrackEncoderConfig& config, Time start = Time());

  Result<std::optional<TrackEncoderSample>> decode(std::span<const std::byte> wire, Time receive_time);
  Result<std::optional<TrackEncoderSample>> decode(const CanFrame& frame, Time receive_time);

  // Heartbeat timeouts at `now` (no-op without the CANopen preset).
  void update(Time now);
  // Heartbeat supervision; nullptr without the CANopen preset.
  const CanopenHeartbeatMonitor* heartbeat_monitor() const { return heartbeat_ ? &*heartbeat_ : nullptr; }
  const TrackEncoderDecoderStats& stats() const { return stats_; }

 private:
  struct SideState {
    TrackEncoderSide spec;
    CounterUnwrapper position_unwrapper{32};
    std::optional<std::int64_t> ticks;
    bool have_velocity = false;
    double velocity_m_s = 0.0;
    Time velocity_time;
  };
  // Applies the side's signals found in `frame`; true when any matched. Error when a match is too short.
  Result<bool> apply(SideState& side, const CanFrame& frame, Time time);

  SideState left_;
  SideState right_;
  std::optional<CanopenSupervision> canopen_;
  std::optional<CanopenHeartbeatMonitor> heartbeat_;
  std::optional<Time> sync_time_;
  TrackEncoderDecoderStats stats_;
};

}  // namespace cairn::drivers
