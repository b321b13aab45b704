#pragma once
// Decoder stage of one canopen_track_encoders source: CAN wire frames (struct can_frame/canfd_frame
// bytes, live or replayed) in, TrackEncoderSamples out, with CANopen heartbeat supervision of the drive
// nodes. The decoder is configured by the source's `track_encoders` block (default: the CANopen TPDO
// preset). Heartbeat timeouts are evaluated at every frame's receive time and, live, also when the bus
// is silent (on_idle with the host clock; never on replay, where the host clock means nothing).
//
// Optional: when an actuated lidar mount reads its angle from an encoder on this bus (angle_source:
// can_encoder), the frames carrying that signal are converted to angles and pushed into its feed.
// CAN samples carry the host receive time (or the SYNC arrival with sync_timestamps): no device clock.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/measurements.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/actuator_angle_feed.h"
#include "cairn/daemon/measurement_queue.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

enum class CanErrorReason : std::uint8_t {
  kRejectedWire = 0,   // bytes that are no valid can_frame / canfd_frame
  kRejectedShort,      // a configured frame too short for its signal
  kErrorFrame,         // CAN_ERR_FLAG frames from the driver (bus errors)
  kHeartbeatTimeout,   // a supervised node's heartbeat went overdue
  kEncoderSignal,      // the actuator encoder frame too short for its signal
};
inline constexpr std::size_t kCanErrorReasonCount = 5;
const char* to_string(CanErrorReason reason);

struct CanNodeStats {
  std::uint32_t node_id = 0;
  std::string state;   // NMT state of the latest heartbeat
  std::string health;  // alive / timed_out / never_seen
  std::uint64_t heartbeats = 0;
  std::uint64_t timeouts = 0;
};

struct CanTrackEncoderStageStats {
  std::uint64_t frames = 0;
  std::uint64_t signal_frames = 0;
  std::uint64_t sync_frames = 0;
  std::uint64_t heartbeat_frames = 0;
  std::uint64_t ignored_frames = 0;
  std::uint64_t unpaired = 0;
  std::uint64_t samples = 0;
  std::uint64_t samples_lost = 0;
  std::uint64_t actuator_angles = 0;  // encoder angles pushed to an actuated mount
  std::uint64_t decode_errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
  bool all_operational = false;
  std::vector<CanNodeStats> nodes;
};

class CanTrackEncoderStage : public Stage {
 public:
  // `actuator_encoder`/`angle_feed`: both or neither (see above). `live`: evaluate heartbeats on idle.
  CanTrackEncoderStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                       MeasurementQueue<Stamped<TrackEncoderSample>>& output, bool back_pressure,
                       const std::atomic<bool>& stop, bool live, const ActuatorEncoderOptions* actuator_encoder = nullptr,
                       ActuatorAngleFeed* angle_feed = nullptr);
  ~CanTrackEncoderStage() override;

  bool poll_once(StageMetrics& metrics) override;
  void on_idle(Time now) override;

  CanTrackEncoderStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
