#pragma once
// Decoder stage of one Xsens MTi source: serial read() chunks in, ImuSamples out. The byte stream goes
// through the Xbus frame parser (resynchronises on garbage, verifies checksums), MTData2 frames through
// the MTData2 decoder, and a sample with RateOfTurn and Acceleration becomes an ImuSample whose
// SampleTimeFine (10 kHz, unwrapped) is mapped to host time by a DeviceClockModel fed with (device time,
// chunk receive time). Samples without SampleTimeFine are stamped with the receive time.
// Errors are counted per reason (fixed enum, atomics); nothing throws after construction.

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

enum class XsensErrorReason : std::uint8_t {
  kBadBusId = 0,        // Xbus candidates rejected by the frame parser …
  kBadExtendedLength,
  kBadChecksum,
  kTruncatedAtEnd,
  kMtData2Truncated,    // an MTData2 packet ran past its payload
  kMtData2BadSize,      // known XDI with an inconsistent size byte
  kMtData2Duplicate,    // an XDI repeated within one message
  kDeviceError,         // an Error message (MID 0x42) from the device
};
inline constexpr std::size_t kXsensErrorReasonCount = 8;
const char* to_string(XsensErrorReason reason);

struct XsensStageStats {
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;            // checksum-verified frames
  std::uint64_t mtdata2 = 0;
  std::uint64_t other_frames = 0;      // acknowledgements, WakeUp, … (not errors)
  std::uint64_t skipped_bytes = 0;     // outside every frame (e.g. joining the stream mid-frame)
  std::uint64_t unknown_packets = 0;   // MTData2 XDIs not in the table (skipped, not errors)
  std::uint64_t without_imu = 0;       // MTData2 without RateOfTurn + Acceleration
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_samples_lost = 0;  // the output queue could not take them
  std::uint64_t decode_errors = 0;
  std::map<std::string, std::uint64_t> errors_by_reason;
  double clock_offset_ns = 0.0;
  double clock_drift_ppm = 0.0;
  std::uint64_t clock_resets = 0;
  std::uint64_t clock_outliers = 0;
};

class XsensStage : public Stage {
 public:
  // `frames_decoded` (optional, e.g. SourceCounters::frames): incremented per MTData2 message, for the
  // health monitor's rate of this serial source.
  XsensStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
             MeasurementQueue<Stamped<ImuSample>>& output, bool back_pressure, const std::atomic<bool>& stop,
             std::atomic<std::uint64_t>* frames_decoded = nullptr);
  ~XsensStage() override;

  bool poll_once(StageMetrics& metrics) override;
  void finish() override;  // end of stream: a frame cut off by the end is counted

  XsensStageStats stats() const;  // any thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn::daemon
