#include "cairn/drivers/xsens/xsens_imu_sample.h"

#include <numbers>

namespace cairn::drivers {
namespace {

// Rotation taking vectors expressed in `from` into ENU. NED→ENU swaps x/y and negates z; NWU→ENU is a
// +90° turn about z (north→y, west→−x).
Eigen::Quaterniond enu_from(XsensCoordinates from) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (from == XsensCoordinates::kNed) {
    r << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  } else if (from == XsensCoordinates::kNwu) {
    r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  }
  return Eigen::Quaterniond(r);
}

}  // namespace

std::uint64_t XsensSampleTimeUnwrapper::unwrap(std::uint32_t ticks) {
  if (!initialised_) {
    initialised_ = true;
    last_ = ticks;
    return ticks;
  }
  const std::uint32_t forward = ticks - last_;  // modulo 2^32
  if (forward < 0x80000000U) {
    if (ticks < last_) ++wraps_;
    last_ = ticks;
  } else if (ticks > last_) {
    // A small step back across the wrap point: belongs to the previous lap.
    return ((wraps_ - (wraps_ > 0 ? 1 : 0)) << 32) + ticks;
  }
  return (wraps_ << 32) + ticks;
}

std::optional<Eigen::Quaterniond> xsens_orientation_enu(const XsensMtData2& m) {
  if (m.quaternion) {
    const auto& q = *m.quaternion;
    const Eigen::Quaterniond q_frame_sensor(q[0], q[1], q[2], q[3]);
    return (enu_from(q.coordinates()) * q_frame_sensor).normalized();
  }
  if (m.euler_angles) {
    const auto& e = *m.euler_angles;
    constexpr double kDeg = std::numbers::pi / 180.0;
    const Eigen::Quaterniond q_frame_sensor = Eigen::AngleAxisd(e[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                                              Eigen::AngleAxisd(e[1] * kDeg, Eigen::Vector3d::UnitY()) *
                                              Eigen::AngleAxisd(e[0] * kDeg, Eigen::Vector3d::UnitX());
    return (enu_from(e.coordinates()) * q_frame_sensor).normalized();
  }
  return std::nullopt;
}

std::optional<ImuSample> to_imu_sample(const XsensMtData2& m, Time receive_time, XsensSampleTimeUnwrapper* clock) {
  if (!m.rate_of_turn || !m.acceleration) return std::nullopt;
  ImuSample s;
  s.receive_time = receive_time;
  if (m.sample_time_fine) {
    const std::uint64_t ticks = clock != nullptr ? clock->unwrap(*m.sample_time_fine) : *m.sample_time_fine;
    s.device_time = xsens_sample_time_fine_to_time(ticks);
  }
  const auto& w = *m.rate_of_turn;
  const auto& a = *m.acceleration;
  s.angular_velocity_rad_s = Eigen::Vector3d(w[0], w[1], w[2]);
  s.linear_acceleration_m_s2 = Eigen::Vector3d(a[0], a[1], a[2]);
  s.orientation = xsens_orientation_enu(m);
  return s;
}

}  // namespace cairn::drivers
