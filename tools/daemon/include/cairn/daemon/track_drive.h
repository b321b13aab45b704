#pragma once
// cairnd's motor command thread (profile drive.*): every period_s it takes the newest body-twist
// setpoint (the operator's rt/cmd_vel, handed over by the DDS outlet), runs it through the
// MotorCommandLimiter (skid-steer inverse kinematics, speed and acceleration limits, dead-man) and
// sends the track speeds as CAN frames (TrackCommandEncoding: by default RPDO1 0x60FF target
// velocity of each drive) on the tracks source's bus: SocketCAN (can.interface) or, for a
// can.candump_stream source, `candump -L` lines into the same character device (candump_stream_writer.h;
// the simulator's tracks pty). Frames are sent every cycle, zero included, so the drives' own
// watchdogs see a live master.
//
// Holds: while hold(true) is in effect (PAUSE, or a mode other than manual) every cycle sends zero,
// within one cycle, and after release the tracks stay at zero until a setpoint newer than the release
// arrives (the limiter's e-stop semantics). On shutdown one last zero command goes out.
//
// Errors: construction throws std::runtime_error naming the source when the bus cannot be opened
// (start-up); a failed send is counted (send_errors, first reason logged, then rate-limited), never
// thrown. Thread-safety: set_setpoint() from one producer thread (the outlet), hold() from any
// thread, stats() from any thread.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "cairn/core/latest_value_mailbox.h"
#include "cairn/core/logging.h"
#include "cairn/core/time.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/stage_metrics.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/track_motor_command.h"

namespace cairn::daemon {

struct TrackDriveStats {
  std::uint64_t cycles = 0;
  std::uint64_t setpoints = 0;       // setpoints taken from the mailbox
  std::uint64_t frames_sent = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t deadman_cycles = 0;  // cycles that sent zero because the setpoint was too old
  std::uint64_t held_cycles = 0;     // cycles that sent zero because of hold()
  std::uint64_t saturated_cycles = 0;
  double last_left_m_s = 0.0;        // the last speeds sent
  double last_right_m_s = 0.0;
};

// Where the frames go; one implementation per CAN transport.
class CanFrameSender {
 public:
  virtual ~CanFrameSender() = default;
  virtual Result<void> send(const drivers::CanFrame& frame) = 0;
  virtual std::string describe() const = 0;
};

// The tracks source's bus: throws std::runtime_error "drive: source '<name>': <reason>".
std::unique_ptr<CanFrameSender> open_can_frame_sender(const SourceOptions& tracks);

class TrackDrive {
 public:
  TrackDrive(const DriveOptions& options, std::unique_ptr<CanFrameSender> sender);
  ~TrackDrive();
  TrackDrive(const TrackDrive&) = delete;
  TrackDrive& operator=(const TrackDrive&) = delete;

  // Producer side (one thread): the newest operator setpoint, received at `receive_time` (monotonic).
  void set_setpoint(drivers::BodyTwist twist, Time receive_time);
  void hold(bool active) { hold_.store(active, std::memory_order_release); }

  void start(const std::atomic<bool>& stop);
  void join();
  StageMetrics& metrics() { return metrics_; }
  TrackDriveStats stats() const;
  const std::string& bus() const { return bus_; }

 private:
  void run(const std::atomic<bool>& stop);
  void send(drivers::TrackSpeeds speeds);

  DriveOptions options_;
  std::unique_ptr<CanFrameSender> sender_;
  std::string bus_;
  drivers::MotorCommandLimiter limiter_;
  LatestValueMailbox<drivers::BodyTwistSample> setpoints_;
  std::atomic<bool> hold_{false};
  StageMetrics metrics_{"drive"};
  RateLimitedLog failure_log_{Duration::seconds(5.0)};
  std::thread thread_;
  // Written by the drive thread, read by stats().
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> setpoint_count_{0};
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> send_errors_{0};
  std::atomic<std::uint64_t> deadman_cycles_{0};
  std::atomic<std::uint64_t> held_cycles_{0};
  std::atomic<std::uint64_t> saturated_cycles_{0};
  std::atomic<double> last_left_{0.0};
  std::atomic<double> last_right_{0.0};
};

}  // namespace cairn::daemon
