#pragma once
// A TI mmWave radar running the out-of-box demo: at `rate_hz` one output frame (drivers'
// encode_ti_mmwave_frame: detected points TLV 1 + side info TLV 7) on its data UART. Detections come
// from a grid of rays over the field of view, each hit kept with `detection_probability`, position noise
// added, Doppler = radial speed of the static world relative to the moving sensor (positive = away).
// Fog does not affect it. The profile mount is taken as the radar pose in ROS convention (x boresight,
// y left); points are written in the TI frame (x right, y boresight, z up).

#include <cstdint>
#include <string>
#include <vector>

#include "cairn/core/transform.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"
#include "cairn/sim/world.h"

namespace cairn::sim {

class RadarSimulator final : public DeviceSimulator {
 public:
  RadarSimulator(const RadarOptions& options, const World& world, const Trajectory& trajectory,
                 const Rigid3d& T_base_radar, std::uint16_t stream, std::uint32_t baud_rate, Time start,
                 double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

 private:
  std::int64_t frame_ns(std::uint64_t k) const;
  std::string name_ = "radar";
  RadarOptions options_;
  const World& world_;
  const Trajectory& trajectory_;
  Rigid3d T_base_radar_;
  std::uint16_t stream_;
  std::uint32_t baud_rate_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  std::uint64_t index_ = 0;
  std::vector<std::byte> frame_;
};

}  // namespace cairn::sim
