#pragma once
// The simulated Safecast bGeigie Nano (DosimeterOptions in scenario.h): one log line every 5 s on the
// dosimeter source's serial stream, received after its transfer time at the port's baud rate. The
// dosimeter sits at the source's mount on the robot. The path through solids between it and each
// radiation source is summed from the world's surfaces along the segment (entering and leaving
// alternate), so overlapping solids count only approximately.

#include <array>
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

// Metres of solid the straight segment from `from` to `to` crosses.
double solid_path_m(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to);

// Expected dose rate (µSv/h) at `position`: background plus every source, inverse square (no closer
// than 0.1 m) and attenuated through solids.
double expected_dose_rate_usv_h(const DosimeterOptions& options, const World& world, const Eigen::Vector3d& position);

class DosimeterSimulator final : public DeviceSimulator {
 public:
  DosimeterSimulator(const DosimeterOptions& options, const World& world, const Trajectory& trajectory,
                     const Rigid3d& T_base_dosimeter, std::uint16_t stream, std::uint32_t baud_rate, Time start,
                     double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

 private:
  std::int64_t receive_ns(std::uint64_t k) const;
  std::uint32_t poisson(double mean);
  std::string name_ = "dosimeter";
  DosimeterOptions options_;
  const World& world_;
  const Trajectory& trajectory_;
  Rigid3d T_base_dosimeter_;
  std::uint16_t stream_;
  std::uint32_t baud_rate_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  std::uint64_t index_ = 0;        // 5 s intervals emitted
  std::array<std::uint32_t, 12> window_{};  // the last 12 five-second counts (ring)
  std::uint64_t total_counts_ = 0;
  std::string line_;
};

}  // namespace cairn::sim
