#pragma once
// Decoder stage of one Ouster lidar source (its `data` stream): UDP lidar packets in, full frames out as
// LidarSweeps to mapping (the same queue as the Velodyne stages). The sensor metadata (source
// `ouster.metadata_path`) gives the packet profile, W×H and beam intrinsics; packets go through the
// scan batcher (frame cuts, late and malformed packets), each completed frame through the XYZ lookup
// table. Every column's timestamp is device time, mapped to host CLOCK_MONOTONIC by a DeviceClockModel
// fed with (newest column timestamp, receive time) per packet; a point's time is its column's.
// Points outside [lidar.min_range_m, lidar.max_range_m] and zero ranges are dropped.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

enum class OusterErrorReason : std::uint8_t {
  kRejectedPacket = 0,  // wrong size for the metadata's profile, wrong packet type
  kReorderedPacket,     // a late packet of the previous frame (dropped)
  kInitIdChange,        // the sensor re-initialised mid-stream
};
inline constexpr std::size_t kOusterErrorReasonCount = 3;
const char* to_string(OusterErrorReason reason);

struct OusterStageStats {
  std::uint64_t packets = 0;          // lidar packets accepted
  std::uint64_t other_packets = 0;    // packets of other streams of the source (imu), not decoded here
  std::uint64_t frames = 0;
  std::uint64_t incomplete_frames = 0;  // frames with columns missing inside the column window
  std::uint64_t points = 0;           // non-zero ranges
  std::uint64_t points_kept = 0;      // inside the range gate
  std::uint64_t sweeps = 0;
  std::uint64_t sweeps_dropped = 0;
  std::uint64_t decode_errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
  double clock_offset_ns = 0.0;
  double clock_drift_ppm = 0.0;
  std::uint64_t clock_resets = 0;
  std::uint64_t clock_outliers = 0;
};

class OusterStage : public Stage {
 public:
  // Throws std::runtime_error naming the file when the metadata cannot be read or describes a packet
  // format this build cannot decode (start-up).
  OusterStage(const SourceOptions& source, std::uint32_t source_index, std::uint16_t data_stream_id,
              BoundedQueue& input, PacketPool& pool, ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
              bool back_pressure, const std::atomic<bool>& stop);
  ~OusterStage() override;

  bool poll_once(StageMetrics& metrics) override;
  void finish() override;  // the frame in progress at the end of the stream is handed over too

  OusterStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
