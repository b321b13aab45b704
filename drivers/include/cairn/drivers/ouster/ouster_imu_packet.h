#pragma once
// Ouster IMU packets (protocols.md §2.7). Pure decoders, all fields little-endian.
//  LEGACY (48 B): sys ts u64 @0, accel read time u64 @8, gyro read time u64 @16, accel xyz f32 @24 (g),
//    gyro xyz f32 @36 (deg/s). Sample time = gyro read time (as the SDK / ROS driver).
//  ACCEL32_GYRO32_NMEA: 32-byte packet header (type u16 = 2 @0, frame id u16 @2, init id 24 bit @4,
//    serial 40 bit @7), 100-byte NMEA block (ts u64 + NUL-padded sentence), N × 36-byte measurements
//    (ts u64 @0, measurement id u16 @8, status u16 @10 bit 0 valid, accel xyz f32 @12 m/s², gyro xyz
//    f32 @24 rad/s), 32-byte footer.
// Outputs are converted to SI (m/s², rad/s) and stay in the IMU frame; to_sensor_frame() applies the
// rotation of imu_to_sensor_transform.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/result.h"
#include "cairn/drivers/ouster/ouster_metadata.h"

namespace cairn::drivers {

inline constexpr double kStandardGravity_m_s2 = 9.80665;

struct OusterImuMeasurement {
  std::uint64_t timestamp_ns = 0;      // sample time (LEGACY: gyro read time)
  std::uint64_t sys_timestamp_ns = 0;  // LEGACY only
  std::uint64_t accel_timestamp_ns = 0;
  std::uint64_t gyro_timestamp_ns = 0;
  std::uint16_t measurement_id = 0;    // NMEA profile only
  bool valid = true;                   // NMEA profile: status bit 0
  std::array<double, 3> acceleration_m_s2{};  // IMU frame
  std::array<double, 3> angular_velocity_rad_s{};
};

struct OusterImuPacket {
  std::uint32_t frame_id = 0;
  std::uint32_t init_id = 0;
  std::uint64_t nmea_timestamp_ns = 0;
  std::string nmea_sentence;  // empty when no sentence
  std::vector<OusterImuMeasurement> measurements;
};

// Error unless exactly 48 bytes.
Result<OusterImuMeasurement> decode_ouster_legacy_imu_packet(std::span<const std::byte> packet);
// Error when shorter than header + NMEA + footer, when the measurement area is not a multiple of 36
// bytes, or when the packet type is not 2.
Result<OusterImuPacket> decode_ouster_nmea_imu_packet(std::span<const std::byte> packet);

// Rotates into the sensor frame (rotation part of imu_to_sensor_transform) and sets device_time.
ImuSample to_sensor_frame(const OusterImuMeasurement& m, const OusterMetadata& metadata, Time receive_time);

}  // namespace cairn::drivers
