#include "cairn/drivers/ouster/ouster_imu_packet.h"

#include <numbers>

#include "ouster_le_bytes.h"

namespace cairn::drivers {
namespace {

using ouster_detail::read_f32;
using ouster_detail::read_le;
using ouster_detail::read_u16;
using ouster_detail::read_u64;

constexpr std::size_t kLegacySize = 48;
constexpr std::size_t kHeaderSize = 32;
constexpr std::size_t kNmeaSize = 100;
constexpr std::size_t kFooterSize = 32;
constexpr std::size_t kMeasurementSize = 36;
constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

Result<OusterImuMeasurement> decode_ouster_legacy_imu_packet(std::span<const std::byte> p) {
  if (p.size() != kLegacySize) {
    return Error{"ouster legacy imu packet: " + std::to_string(p.size()) + " bytes, expected 48"};
  }
  OusterImuMeasurement m;
  m.sys_timestamp_ns = read_u64(p, 0);
  m.accel_timestamp_ns = read_u64(p, 8);
  m.gyro_timestamp_ns = read_u64(p, 16);
  m.timestamp_ns = m.gyro_timestamp_ns;
  for (std::size_t k = 0; k < 3; ++k) {
    m.acceleration_m_s2[k] = static_cast<double>(read_f32(p, 24 + 4 * k)) * kStandardGravity_m_s2;
    m.angular_velocity_rad_s[k] = static_cast<double>(read_f32(p, 36 + 4 * k)) * kDegToRad;
  }
  return m;
}

Result<OusterImuPacket> decode_ouster_nmea_imu_packet(std::span<const std::byte> p) {
  constexpr std::size_t kFixed = kHeaderSize + kNmeaSize + kFooterSize;
  if (p.size() < kFixed || (p.size() - kFixed) % kMeasurementSize != 0) {
    return Error{"ouster ACCEL32_GYRO32_NMEA imu packet: " + std::to_string(p.size()) +
                 " bytes is not 164 + 36·N"};
  }
  const std::uint16_t type = read_u16(p, 0);
  if (type != 2) return Error{"ouster imu packet: packet type " + std::to_string(type) + ", expected 2 (imu)"};
  OusterImuPacket out;
  out.frame_id = read_u16(p, 2);
  out.init_id = static_cast<std::uint32_t>(read_le(p, 4, 3));
  out.nmea_timestamp_ns = read_u64(p, kHeaderSize);
  for (std::size_t i = kHeaderSize + 8; i < kHeaderSize + kNmeaSize; ++i) {
    const char c = static_cast<char>(p[i]);
    if (c == '\0') break;
    out.nmea_sentence.push_back(c);
  }
  const std::size_t n = (p.size() - kFixed) / kMeasurementSize;
  out.measurements.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t b = kHeaderSize + kNmeaSize + j * kMeasurementSize;
    OusterImuMeasurement m;
    m.timestamp_ns = read_u64(p, b);
    m.accel_timestamp_ns = m.timestamp_ns;
    m.gyro_timestamp_ns = m.timestamp_ns;
    m.measurement_id = read_u16(p, b + 8);
    m.valid = (read_u16(p, b + 10) & 1U) != 0;
    for (std::size_t k = 0; k < 3; ++k) {
      m.acceleration_m_s2[k] = static_cast<double>(read_f32(p, b + 12 + 4 * k));
      m.angular_velocity_rad_s[k] = static_cast<double>(read_f32(p, b + 24 + 4 * k));
    }
    out.measurements.push_back(m);
  }
  return out;
}

ImuSample to_sensor_frame(const OusterImuMeasurement& m, const OusterMetadata& md, Time receive_time) {
  const auto& t = md.imu_to_sensor_transform;
  Eigen::Matrix3d r;
  r << t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10];
  ImuSample s;
  s.receive_time = receive_time;
  s.device_time = Time::from_ns(static_cast<std::int64_t>(m.timestamp_ns));
  s.linear_acceleration_m_s2 = r * Eigen::Vector3d(m.acceleration_m_s2[0], m.acceleration_m_s2[1], m.acceleration_m_s2[2]);
  s.angular_velocity_rad_s =
      r * Eigen::Vector3d(m.angular_velocity_rad_s[0], m.angular_velocity_rad_s[1], m.angular_velocity_rad_s[2]);
  return s;
}

}  // namespace cairn::drivers
