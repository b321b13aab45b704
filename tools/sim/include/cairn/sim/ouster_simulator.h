#pragma once
// A static (not actuated unless the profile says so) Ouster OS0-128 as real bytes: lidar packets in the
// RNG19_RFL8_SIG16_NIR16 profile (32-byte packet header, 16 columns of a 12-byte header + 128 pixels of
// 12 bytes, 32-byte footer; protocols.md §2.3), in 1024x10 or 2048x10 mode. The geometry is the one of
// the metadata JSON the profile's source names (ouster.metadata_path), so cairn's Ouster decoder and
// its XYZ table (protocols.md §2.5) reconstruct the ray-cast points: pixel (row i, measurement id m)
// is cast from its beam origin B = (n cos θ_enc, n sin θ_enc, n_z) along the beam direction, both
// through lidar_to_sensor_transform, and its range is the hit distance + d = √(n² + n_z²) (the SDK
// formula subtracts d again), plus Gaussian noise, rounded to mm.
// Timing: column m of frame f is measured at f · T + ⌊m · T / W⌋ ns after t = 0 (T = 1 s / fps); the
// column timestamp is that instant on the receive-time clock (the device clock is the host clock). A
// packet is received when its last column period ends. Frame ids count frames (mod 2^16), measurement
// ids are the column index 0..W−1, init id and serial come from the metadata.
// Per pixel: reflectivity = 100 · material reflectivity (the calibrated 0..100 scale of a Lambertian
// target), signal from reflectivity, incidence and range, near-IR a constant ambient. No return (nothing
// hit within max_range_m) and fog dropout give range 0 as the VLP-16 simulator does (fog: survives with
// probability exp(−2τ), else a short weak return with probability fog_backscatter, else 0).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/sim/device_simulator.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/random.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {

// Columns per frame of an Ouster lidar mode name the simulator supports ("1024x10", "2048x10"), else 0.
int ouster_mode_columns(const std::string& mode);

// The metadata JSON (nested FW 2.x layout) of the simulated OS0-128 in `mode`: 128 beams evenly over
// +45°..−45°, the OS0 beam azimuth pattern (±4.22°, ±1.41°), lidar_origin_to_beam_origin 27.67 mm,
// RNG19_RFL8_SIG16_NIR16 with 16 columns per packet. Deterministic text (the files in config/ouster/
// are this output). Throws std::invalid_argument for an unsupported mode.
std::string os0_128_metadata_json(const std::string& mode);

// Throws std::runtime_error naming what differs when `metadata` is not something this simulator can
// emit for `mode` (profile, 128 pixels, 16 columns per packet, W of the mode, fps 10).
void check_ouster_metadata(const drivers::OusterMetadata& metadata, const std::string& mode);

class OusterSimulator final : public DeviceSimulator {
 public:
  // `metadata` must pass check_ouster_metadata(metadata, options.mode) (throws otherwise).
  OusterSimulator(const OusterOptions& options, const drivers::OusterMetadata& metadata, const World& world,
                  const Trajectory& trajectory, MountModel mount, std::uint16_t data_stream, Time start,
                  double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

  std::uint64_t packets() const { return packet_index_; }
  std::size_t packet_size() const { return packet_.size(); }
  // Offset of column m within the frame, ns.
  std::int64_t column_offset_ns(int m) const { return static_cast<std::int64_t>(m) * frame_ns_ / width_; }

  static constexpr int kColumnsPerPacket = 16;
  static constexpr int kPixels = 128;
  static constexpr std::size_t kPacketHeaderBytes = 32;
  static constexpr std::size_t kColumnHeaderBytes = 12;
  static constexpr std::size_t kPixelBytes = 12;
  static constexpr std::size_t kPacketFooterBytes = 32;

 private:
  std::int64_t column_time_ns(std::uint64_t global_column) const;
  void build_packet(std::uint64_t packet_index);

  std::string name_ = "ouster";
  OusterOptions options_;
  const World& world_;
  const Trajectory& trajectory_;
  MountModel mount_;
  std::uint16_t stream_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  int width_ = 1024;
  std::int64_t frame_ns_ = 100'000'000;
  std::uint64_t packets_per_frame_ = 64;
  std::uint32_t init_id_ = 0;
  std::uint64_t serial_ = 0;
  double d_m_ = 0.0;  // √(n² + n_z²), m
  // Per row: sensor-frame-independent beam parts in the lidar frame.
  std::array<double, kPixels> cos_alt_{};
  std::array<double, kPixels> sin_alt_{};
  std::array<double, kPixels> cos_az_{};   // of θ_az = −az
  std::array<double, kPixels> sin_az_{};
  double n_m_ = 0.0;
  double nz_m_ = 0.0;
  Eigen::Matrix3d R_sensor_lidar_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_sensor_lidar_m_ = Eigen::Vector3d::Zero();
  std::uint64_t packet_index_ = 0;
  std::vector<std::byte> packet_;
};

// The OS0's IMU as LEGACY 48-byte IMU packets (protocols.md §2.7) at 100 Hz on the source's `imu`
// stream: system, accel and gyro read times = the sample instant on the receive-time clock (the same
// clock as the lidar columns), acceleration in g (specific force) and angular velocity in deg/s, in the
// IMU frame: sensor pose (robot trajectory × mount) × imu_to_sensor_transform of the metadata. White
// noise only (gyro 0.01 °/s/√Hz, accel 100 µg/√Hz, an InvenSense-class part). Received at the sample time.
class OusterImuSimulator final : public DeviceSimulator {
 public:
  static constexpr std::int64_t kPeriodNs = 10'000'000;
  static constexpr std::size_t kPacketBytes = 48;

  OusterImuSimulator(const drivers::OusterMetadata& metadata, const Trajectory& trajectory, MountModel mount,
                     std::uint16_t imu_stream, Time start, double duration_s, std::uint64_t seed);

  const std::string& name() const override { return name_; }
  Time next_time() const override;
  void emit_next(const EmitFn& emit) override;

 private:
  std::string name_ = "ouster_imu";
  const Trajectory& trajectory_;
  MountModel mount_;
  std::uint16_t stream_;
  Time start_;
  std::int64_t end_ns_;
  Random random_;
  Rigid3d T_sensor_imu_;
  std::uint64_t index_ = 0;
  std::array<std::byte, kPacketBytes> packet_{};
};

}  // namespace cairn::sim
