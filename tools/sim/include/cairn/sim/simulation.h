#pragma once
// One simulator run: a scenario, the robot profile that names its devices (config/profiles/sim.yaml
// unless overridden), the precomputed trajectory and one DeviceSimulator per enabled sensor. run()
// merges the devices' messages in receive-time order (ties: device order) and hands each to the
// callback; record() writes them with RawRecordingWriter, i.e. the same MCAP layout cairnd records;
// cairn-sim --live hands them to a LiveEmitter (live_emitter.h) instead.
// A run is a pure function of (scenario, profile, seed, duration) — and, with the commanded drive, of
// the commands and their times: same inputs → identical bytes. With the commanded drive the
// trajectory is stepped on demand, kLookaheadS ahead of the next message.
// Construction throws (config/start-up path) when a sensor's source is missing from the profile or
// has the wrong device kind.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/can/track_command_encoder.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {

struct SimulationOptions {
  std::uint64_t seed = 1;
  std::optional<double> duration_s;                 // default: the scenario's
  std::optional<std::filesystem::path> profile;     // default: the scenario's
};

struct RunStats {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::vector<std::uint64_t> messages_per_stream;   // indexed by stream id
};

class Simulation {
 public:
  // Commanded drive: how far past the next message the motion is computed (the devices look up to
  // 5.1 ms ahead: the 100 Hz IMU's half interval); also the latency of a command.
  static constexpr double kLookaheadS = 0.01;

  Simulation(const Scenario& scenario, const SimulationOptions& options);
  ~Simulation();

  const daemon::RobotProfile& profile() const { return profile_; }
  const daemon::RawStreamTable& streams() const { return *streams_; }
  const Trajectory& trajectory() const { return *trajectory_; }
  const Scenario& scenario() const { return scenario_; }
  Time start_time() const { return start_; }
  double duration_s() const { return duration_s_; }
  std::vector<std::string> device_names() const;
  // The metadata JSON of the simulated Ouster (the profile source's ouster.metadata_path); empty when
  // the scenario has no Ouster.
  const std::filesystem::path& ouster_metadata_path() const { return ouster_metadata_path_; }

  // Runs every device to the end (once per Simulation object), or until *stop becomes true (checked
  // before each message; live mode).
  RunStats run(const EmitFn& emit, const std::atomic<bool>* stop = nullptr);
  // Commanded drive (robot.drive: commanded): a CAN frame cairnd sent at simulated time `sim_time`;
  // the track drives' RPDO1 target velocities (0x60FF at byte 0, the tracks' node ids and mechanics)
  // become track commands, anything else is ignored. Call between messages (single-threaded).
  void on_can_frame(Time sim_time, const drivers::CanFrame& frame);
  bool commanded() const { return scenario_.robot.drive == DriveMode::kCommanded; }
  std::uint64_t drive_commands() const { return trajectory_->commands_received(); }
  std::uint64_t rejected_drive_frames() const { return rejected_drive_frames_; }

  // run() into a raw recording at `path`.
  RunStats record(const std::filesystem::path& path);

 private:
  const daemon::SourceOptions& source(const std::string& name, daemon::DeviceKind kind) const;
  std::uint16_t stream_of(const std::string& source_name, const std::string& stream_name) const;

  const Scenario& scenario_;
  daemon::RobotProfile profile_;
  std::unique_ptr<daemon::RawStreamTable> streams_;
  std::unique_ptr<Trajectory> trajectory_;
  std::vector<std::unique_ptr<DeviceSimulator>> devices_;
  Time start_;
  double duration_s_ = 0.0;
  std::filesystem::path ouster_metadata_path_;
  bool ran_ = false;
  drivers::TrackCommandEncoding drive_encoding_;
  std::uint64_t rejected_drive_frames_ = 0;
};

}  // namespace cairn::sim
