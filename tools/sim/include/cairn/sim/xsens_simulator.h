#pragma once
// An Xsens MTi-100 streaming MTData2 (MID 0x36) over its serial line: PacketCounter, SampleTimeFine
// (10 kHz device ticks), Quaternion (sensor → ENU, float32), Acceleration and RateOfTurn (sensor frame,
// float32) and StatusWord, each message one Xbus frame (drivers' encode_xbus_frame) delivered as one
// serial chunk when its last byte has crossed the line (baud rate of the profile source).
// Motion from the trajectory by central differences (±2 ms) of the IMU pose (robot × mount); white
// noise from the noise densities × √rate, biases drawn from the stability values and drifting as a
// random walk (the stability reached after ~100 s). The world frame is taken as ENU.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {

// One MTData2 message's content (what the encoder writes).
struct MtData2Content {
  std::uint16_t packet_counter = 0;
  std::uint32_t sample_time_fine = 0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_of_turn_rad_s = Eigen::Vector3d::Zero();
  std::uint32_t status_word = 0x00000003;  // self-test ok, filter valid
};

// Appends the MTData2 payload (XDI u16 BE, size u8, big-endian values) for `content` to `out`.
void encode_mtdata2_payload(const MtData2Content& content, std::vector<std::byte>& out);

class XsensSimulator final : public DeviceSimulator {
 public:
  XsensSimulator(const ImuOptions& options, const Trajectory& trajectory, const Rigid3d& T_base_imu,
                 std::uint16_t stream, std::uint32_t baud_rate, Time start, double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

  static constexpr std::uint32_t kFirstSampleTimeFine = 1'000'000;  // device clock at t = 0 (100 s)

 private:
  std::int64_t sample_ns(std::uint64_t k) const;
  std::int64_t transfer_ns() const;

  std::string name_ = "imu";
  ImuOptions options_;
  const Trajectory& trajectory_;
  Rigid3d T_base_imu_;
  std::uint16_t stream_;
  std::uint32_t baud_rate_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  std::uint64_t index_ = 0;
  std::int64_t ticks_per_sample_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  std::vector<std::byte> payload_;
  std::vector<std::byte> frame_;
};

}  // namespace cairn::sim
