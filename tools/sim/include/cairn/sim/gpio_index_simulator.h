#pragma once
// The actuator's index pulse of a `gpio_index_pulse` angle source as real bytes: one 32-byte GPIO edge
// record (drivers/gpio/gpio_edge_record.h) per actuator turn, at the time the simulated mount passes
// θ = 0 (mod 2π) — the config convention (`mount` is the sensor pose at the index pulse). The edge
// time carries a Gaussian jitter (σ = `jitter_s`, clamped to ±4 σ, seeded); the record's receive time
// is the edge time plus 50..100 µs (the line-event read). Line and direction come from the profile's
// gpio source (`edge: falling` → falling edges; `rising` and `both` → rising). Recording only: cairnd
// has no loopback transport for GPIO, so LiveEmitter skips the stream (with a warning).

#include <array>
#include <cstdint>
#include <string>

#include "cairn/core/measurements.h"
#include "cairn/daemon/profile.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/random.h"

namespace cairn::sim {

class GpioIndexSimulator final : public DeviceSimulator {
 public:
  // `mount` is the actuated mount whose turns are indexed; `index_source` the gpio_index_pulse source.
  GpioIndexSimulator(const daemon::SourceOptions& index_source, MountModel mount, std::uint16_t stream, Time start,
                     double duration_s, double jitter_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

  // Simulated time (s after start) of the next index pulse's true θ = 0 crossing.
  double next_crossing_s() const { return crossing_s_; }

 private:
  void advance();

  std::string name_;
  MountModel mount_;
  std::uint16_t stream_;
  Time start_;
  double duration_s_;
  double jitter_s_;
  std::uint32_t line_;
  GpioEdge::Direction direction_;
  Random random_;
  std::int64_t turn_ = 0;        // the next pulse is at θ = 2π · turn_
  double crossing_s_ = 0.0;
  Time event_time_;
  Time receive_time_;
  bool done_ = false;
  std::array<std::byte, 32> record_{};
};

}  // namespace cairn::sim
