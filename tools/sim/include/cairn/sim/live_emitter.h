#pragma once
// Live output of a simulation (cairn-sim --live): each message goes out at its simulated receive time,
// paced in real time against CLOCK_MONOTONIC (the clock cairnd stamps packets with), over the transport
// the robot profile names for its stream:
//   * UDP streams: one datagram per message to 127.0.0.1:<stream port>, whatever the profile's
//     bind_address (the simulator never sends anywhere but loopback; a cairnd bound to 0.0.0.0 or
//     127.0.0.1 receives it).
//   * serial sources: a pseudo-terminal per source (raw mode) whose slave path is published as a
//     symlink at the source's serial.device_path, so an unchanged profile opens it. An existing symlink
//     there is replaced; any other file there is an error (never overwrite a real device node).
//     An xsens_mti pty answers cairnd's start-up configuration (GoToConfig / SetOutputConfiguration /
//     GoToMeasurement, protocols.md §3.6) like an MTi-100 and sends no MTData2 while in config mode.
//   * CAN sources with can.candump_stream: a pty per source like a serial one, symlinked at the
//     candump_stream path, carrying one `candump -L` line per frame ("(1700000000.123456) can0
//     181#...", wall-clock stamp at sending) — what `candump -L can0` on the robot would print. A line
//     is never split by a full pty (its tail goes first; new frames are dropped meanwhile, counted).
//     Lines written into a candump pty (cairnd's track-drive commands, `candump -L` format) are parsed
//     and handed to the CAN frame handler (set_can_frame_handler) with their simulated receive time.
//   * CAN sources with can.interface: not emitted (no SocketCAN transport without a vcan interface);
//     one log line names them.
// Host time of simulated time t: host_start + (t − sim_start), host_start = monotonic time when the
// emitter was started (start()). A message the loop is late for goes out at once (lateness counted).
//
// Errors: construction throws (start-up path) when a socket, pty or symlink cannot be made. Sending
// never throws: a full pty (nobody reading) or a refused datagram is counted and the message dropped,
// as a real serial line or network would lose it.
// Thread-safety: one thread (the simulation loop); request_stop() only reads an atomic flag.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_stream_table.h"

namespace cairn::sim {

struct LiveStats {
  std::uint64_t sent = 0;                 // messages written completely
  std::uint64_t dropped = 0;              // pty full, send error or partial write
  std::uint64_t not_emitted = 0;          // messages of streams without a live transport (SocketCAN, GPIO)
  std::uint64_t late = 0;                 // sent more than 1 ms after their due time
  double max_lateness_s = 0.0;
  std::uint64_t xsens_commands = 0;       // configuration commands answered
  std::uint64_t can_frames_received = 0;  // frames cairnd wrote into a candump pty
  std::uint64_t can_lines_rejected = 0;   // lines there that were not a frame
};

// A CAN frame cairnd wrote, with the simulated time it arrived.
using CanFrameHandler = std::function<void(Time sim_time, const drivers::CanFrame& frame)>;

class LiveEmitter {
 public:
  // `stop` is polled while waiting; when it becomes true emit() returns false without sending.
  LiveEmitter(const daemon::RobotProfile& profile, const daemon::RawStreamTable& streams, Time sim_start,
              const std::atomic<bool>& stop);
  ~LiveEmitter();
  LiveEmitter(const LiveEmitter&) = delete;
  LiveEmitter& operator=(const LiveEmitter&) = delete;

  // Frames cairnd writes into a candump pty go here (none before; they are parsed and dropped).
  void set_can_frame_handler(CanFrameHandler handler) { can_frame_handler_ = std::move(handler); }

  // Fixes host_start = now. Call right before the first emit().
  void start();
  Time host_start() const { return host_start_; }
  // Waits until the host time of `receive_time` (answering serial commands meanwhile), then sends.
  // Returns false when stop was requested.
  bool emit(Time receive_time, std::uint16_t stream_id, std::span<const std::byte> bytes);

  const LiveStats& stats() const { return stats_; }
  // "imu -> /dev/pts/3 (symlink /tmp/cairn-sim/imu)" etc., for the start-up log.
  std::vector<std::string> describe() const;

 private:
  struct Udp;
  struct Pty;
  // Waits until `until` (monotonic) or stop; serves pty input meanwhile.
  bool wait_until(Time until);
  void serve_pty_input();
  static std::unique_ptr<Pty> open_pty(const std::string& source_name, const std::string& link_path, const char* key);
  void write_candump_line(Pty& p, std::span<const std::byte> wire);

  const daemon::RawStreamTable& streams_;
  Time sim_start_;
  Time host_start_;
  const std::atomic<bool>& stop_;
  std::vector<std::unique_ptr<Udp>> udp_;  // indexed by stream id (null: not UDP)
  std::vector<std::unique_ptr<Pty>> pty_;  // indexed by stream id (null: neither serial nor candump)
  std::vector<bool> not_live_;             // SocketCAN and other streams without a live transport
  LiveStats stats_;
  CanFrameHandler can_frame_handler_;
};

}  // namespace cairn::sim
