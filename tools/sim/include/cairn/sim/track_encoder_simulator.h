#pragma once
// Two CANopen drive controllers (nodes 1 and 2) as the drivers' canopen_tpdo preset expects them
// (drivers/can/track_encoder_config.h, protocols.md §4.7): a SYNC (0x080) every `sync_period_s`, then
// TPDO1 of each node (0x181, 0x182: position actual value INTEGER32 LE at byte 0, velocity actual
// value INTEGER32 LE counts/s at byte 4), heartbeats 0x700 + node (state 0x05 operational) every
// `heartbeat_period_s`. Values are the commanded track speeds/travel (slip is invisible to them) plus
// Gaussian speed noise. Each frame is one struct can_frame (16 bytes), as CanSocket delivers it.

#include <cstdint>
#include <deque>
#include <string>

#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/track_encoder_config.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {

class TrackEncoderSimulator final : public DeviceSimulator {
 public:
  TrackEncoderSimulator(const TracksOptions& options, const Trajectory& trajectory, std::uint16_t stream, Time start,
                        double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

  // The preset a decoder must use to read these frames.
  const drivers::CanopenTpdoPreset& preset() const { return preset_; }
  static drivers::CanopenTpdoPreset preset_for(const TracksOptions& options);

 private:
  struct Pending {
    std::int64_t t_ns;
    drivers::CanFrame frame;
  };
  void fill_cycle();

  std::string name_ = "tracks";
  TracksOptions options_;
  drivers::CanopenTpdoPreset preset_;
  const Trajectory& trajectory_;
  std::uint16_t stream_;
  Time start_;
  std::int64_t end_ns_;
  std::int64_t period_ns_;
  std::int64_t heartbeat_every_;
  Random random_;
  std::uint64_t cycle_ = 0;
  std::deque<Pending> pending_;
};

}  // namespace cairn::sim
