#pragma once
// One thread per device: reads the transport into preallocated packet slots and hands them to the
// source's consumers (recorder, decoder stage). Live sources open their transport in the constructor
// (throwing std::runtime_error that names the device on failure); replay replaces all of them with one
// ReplaySource that feeds the same fan-outs.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cairn/core/packet_pool.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_packet_fanout.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/stage_metrics.h"
#include "cairn/drivers/transport/serial_port.h"
#include "cairn/drivers/xsens/xsens_configurator.h"
#include "cairn/drivers/xsens/xsens_output_configuration.h"

namespace cairn::daemon {

// Per-source counters, written by the thread that feeds the source (live or replay) — `frames` by the
// source's decoder stage — and read by the health monitor.
struct SourceCounters {
  std::atomic<std::uint64_t> packets{0};  // slots delivered: datagrams, CAN frames, serial read() chunks
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> truncated{0};      // larger than a slot / the receive buffer
  std::atomic<std::uint64_t> receive_errors{0};
  std::atomic<std::uint64_t> pool_exhausted{0};  // no free slot: packet dropped at the source
  std::atomic<std::int64_t> last_packet_ns{INT64_MIN};  // host monotonic arrival of the last packet
  // Serial sources: device frames their decoder stage found in the chunks (Xsens MTData2 messages, TI
  // radar frames); the health monitor's rate counts these, since a chunk is not a frame.
  std::atomic<std::uint64_t> frames{0};
  // CAN candump streams: lines that gave no frame (malformed, overlong, CAN FD without fd_frames).
  std::atomic<std::uint64_t> malformed{0};
  // Stream transports that reopen their path (candump stream): attempts after the writer went away.
  std::atomic<std::uint64_t> reopen_attempts{0};
};

class DeviceSource {
 public:
  DeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
               SourceCounters& counters, int realtime_priority);
  virtual ~DeviceSource();

  void start(const std::atomic<bool>& stop);
  void join();
  StageMetrics& metrics() { return metrics_; }
  bool realtime_refused() const { return realtime_refused_.load(); }

 protected:
  // Runs on the source thread until `stop`; must beat metrics_ at least every ~50 ms.
  virtual void run(const std::atomic<bool>& stop) = 0;
  // Hands a filled slot downstream and updates the counters.
  void deliver(std::uint32_t handle, std::uint16_t stream_id, Time receive_time, std::size_t size,
               const std::atomic<bool>& stop);

  const SourceOptions& options_;
  std::vector<std::uint16_t> stream_ids_;
  RawPacketFanout& fanout_;
  SourceCounters& counters_;
  StageMetrics metrics_;

 private:
  int realtime_priority_;
  std::atomic<bool> realtime_refused_{false};
  std::thread thread_;
};

// Throws std::runtime_error naming the source and device when the transport cannot be opened, or when
// this build has no transport of that kind yet. CAN: "source 'x': SocketCAN not available: <reason>";
// with can.candump_stream: "source 'x': candump stream <path>: <reason>" (candump_stream_source.h).
// A live xsens_mti source with xsens.imu_rate_hz > 0 is configured (configure_xsens) before its
// reader thread exists; a failed handshake throws like an unopenable device. Replay never configures.
std::unique_ptr<DeviceSource> open_device_source(const SourceOptions& options, std::vector<std::uint16_t> stream_ids,
                                                 RawPacketFanout& fanout, SourceCounters& counters,
                                                 int realtime_priority);

// The MTData2 output the daemon asks an Xsens for: PacketCounter and SampleTimeFine in every message,
// Quaternion, Acceleration, RateOfTurn and StatusWord at `imu_rate_hz` (Float32, ENU).
std::vector<drivers::XsensOutputEntry> xsens_imu_output_configuration(std::uint16_t imu_rate_hz);

// GoToConfig → SetOutputConfiguration(xsens_imu_output_configuration) → GoToMeasurement, each resent
// after xsens.ack_timeout_s up to xsens.attempts times. Throws std::runtime_error naming the source,
// the device and the failed step.
drivers::XsensConfigurationReport configure_xsens(drivers::SerialPort& port, const SourceOptions& options);

}  // namespace cairn::daemon
