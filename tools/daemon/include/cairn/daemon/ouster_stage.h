#pragma once
// Decoder stage of one Ouster lidar source (its `data` stream): UDP lidar packets in, full frames out as
// LidarSweeps to mapping (the same queue as the Velodyne stages). The sensor metadata (source
// `ouster.metadata_path`) gives the packet profile, W×H and beam intrinsics; packets go through the
// scan batcher (frame cuts, late and malformed packets), each completed frame through the XYZ lookup
// table. Every column's timestamp is device time, mapped to host CLOCK_MONOTONIC by a DeviceClockModel
// fed with (newest column timestamp, receive time) per packet; a point's time is its column's.
// Points outside [lidar.min_range_m, lidar.max_range_m] and zero ranges are dropped.
//
// The source's `imu` stream (UDP 7503) is decoded here too: each packet becomes ImuSamples (LEGACY
// 48-byte packet: one sample, g → m/s², deg/s → rad/s; ACCEL32_GYRO32_NMEA: one per valid measurement,
// already SI), rotated into the sensor frame by the metadata's imu_to_sensor_transform and handed to the
// measurement sink. The IMU timestamp (LEGACY: gyro read time) is on the same sensor clock as the
// columns but arrives with another latency, so it has its own DeviceClockModel fed with (sample time,
// receive time). A source with only an `imu` stream (no metadata allowed there) is decoded without the
// lidar part: the profile comes from the packet size and the samples stay in the IMU frame (its rotation
// to the sensor frame is the identity on every OS metadata file we have).
// Malformed IMU packets are rejected and counted per reason; nothing throws after construction.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/measurements.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/lidar_sweep.h"
#include "cairn/daemon/measurement_queue.h"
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

enum class OusterImuErrorReason : std::uint8_t {
  kBadSize = 0,             // not 48 bytes (LEGACY) / not 164 + 36·N bytes (ACCEL32_GYRO32_NMEA)
  kBadPacketType,           // ACCEL32_GYRO32_NMEA packet whose type field is not 2 (IMU)
  kInvalidMeasurement,      // ACCEL32_GYRO32_NMEA measurement with its status valid bit clear
  kNonFiniteValue,          // NaN or infinite acceleration / angular velocity
  kImplausibleValue,        // beyond any OS IMU range (> 50 g or > 5000 deg/s): a corrupted packet
  kZeroTimestamp,           // sample time 0 (the sensor has not started its clock)
};
inline constexpr std::size_t kOusterImuErrorReasonCount = 6;
const char* to_string(OusterImuErrorReason reason);

struct OusterImuStageStats {
  std::uint64_t packets = 0;        // IMU packets seen (accepted or not)
  std::uint64_t samples = 0;        // ImuSamples handed to the measurement sink
  std::uint64_t samples_lost = 0;   // the output queue could not take them
  std::uint64_t decode_errors = 0;  // rejected packets / measurements, by reason below
  std::map<std::string, std::uint64_t> errors_by_reason;
  double clock_offset_ns = 0.0;
  double clock_drift_ppm = 0.0;
  std::uint64_t clock_resets = 0;
  std::uint64_t clock_outliers = 0;
  // Over the handed-on samples (0 when none): |acceleration| (≈ 9.81 at rest) and the largest |ω|.
  double acceleration_norm_min_m_s2 = 0.0;
  double acceleration_norm_mean_m_s2 = 0.0;
  double acceleration_norm_max_m_s2 = 0.0;
  double angular_rate_max_rad_s = 0.0;
};

struct OusterStageStats {
  std::uint64_t packets = 0;          // lidar packets accepted
  std::uint64_t other_packets = 0;    // packets of streams of the source that are neither data nor imu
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
  bool has_imu = false;  // the source has an imu stream with an output
  OusterImuStageStats imu;
};

class OusterStage : public Stage {
 public:
  // Lidar and (optionally) IMU. Throws std::runtime_error naming the file when the metadata cannot be
  // read or describes a packet format this build cannot decode (start-up). `imu_output` may be null
  // (then the imu stream's packets are only counted as other packets).
  OusterStage(const SourceOptions& source, std::uint32_t source_index, std::uint16_t data_stream_id,
              BoundedQueue& input, PacketPool& pool, ObjectPool<LidarSweep>& sweeps, BoundedQueue& output,
              bool back_pressure, const std::atomic<bool>& stop,
              std::optional<std::uint16_t> imu_stream_id = std::nullopt,
              MeasurementQueue<Stamped<ImuSample>>* imu_output = nullptr);
  // IMU only: a source with an imu stream and no data stream (no metadata needed).
  OusterStage(const SourceOptions& source, std::uint16_t imu_stream_id, BoundedQueue& input, PacketPool& pool,
              MeasurementQueue<Stamped<ImuSample>>& imu_output, bool back_pressure, const std::atomic<bool>& stop);
  ~OusterStage() override;

  bool poll_once(StageMetrics& metrics) override;
  void finish() override;  // the frame in progress at the end of the stream is handed over too

  OusterStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
