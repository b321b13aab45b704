#pragma once
// A VLP-16 in single-strongest mode as real bytes: 1206-byte data packets (753.5/s, one every
// 24 × 55.296 µs) and a 512-byte position packet each second, encoded by the drivers'
// Vlp16PacketEncoder. Firing n starts 55.296 µs · n after t = 0; laser c fires 2.304 µs · c later
// (protocols.md §1.5). Every beam is cast along the azimuth cairn's decoder will reconstruct (quantized
// block azimuths, §1.6 interpolation) from the beam origin it assumes (vertical offset), from the
// sensor pose at the firing time (robot trajectory × mount, the actuator turning), so decoded points
// lie on the world's surfaces up to the configured Gaussian range noise and the 2 mm quantization.
// Fog: a beam crossing optical depth τ survives with probability exp(−2τ); otherwise it comes back
// from inside the fog (short, weak) with probability `fog_backscatter`, else it is lost (distance 0).
// The packet timestamp is the device clock: µs past the hour of the receive-time clock.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "cairn/drivers/velodyne/velodyne_calibration.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {

struct Vlp16Streams {
  std::uint16_t data = 0;
  std::optional<std::uint16_t> position;
};

class Vlp16Simulator final : public DeviceSimulator {
 public:
  static constexpr std::int64_t kSequenceNs = 55296;
  static constexpr std::int64_t kLaserNs = 2304;
  static constexpr std::int64_t kPacketNs = 24 * kSequenceNs;

  Vlp16Simulator(const Vlp16Options& options, const World& world, const Trajectory& trajectory, MountModel mount,
                 Vlp16Streams streams, Time start, double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

  std::uint64_t packets() const { return packet_index_; }

 private:
  void build_packet(std::int64_t first_firing_ns);

  std::string name_ = "vlp16";
  Vlp16Options options_;
  const World& world_;
  const Trajectory& trajectory_;
  MountModel mount_;
  Vlp16Streams streams_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  drivers::VelodyneCalibration calibration_;
  std::array<double, 16> sin_elevation_{};
  std::array<double, 16> cos_elevation_{};
  std::uint64_t packet_index_ = 0;
  std::int64_t next_position_ns_ = 0;
  std::array<std::byte, 1206> packet_{};
  std::array<std::byte, 512> position_{};
};

}  // namespace cairn::sim
