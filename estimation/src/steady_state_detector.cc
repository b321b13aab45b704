#include "cairn/estimation/steady_state_detector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cairn::estimation {

SteadyStateDetector::SteadyStateDetector(const SteadyStateOptions& options) : options_(options) {
  if (!(options.window_s > 0.0)) {
    throw std::invalid_argument("SteadyStateOptions.window_s must be > 0");
  }
}

void SteadyStateDetector::add_imu(Time time, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2) {
  imu_.push_back({time, gyro_rad_s, accel_m_s2});
  const Time oldest_kept = time - Duration::seconds(options_.window_s);
  // Keep one sample at or before the window start so "window filled" can be judged.
  while (imu_.size() > 2 && imu_[1].time <= oldest_kept) {
    imu_.pop_front();
  }
}

void SteadyStateDetector::add_tracks(Time time, double left_velocity_m_s, double right_velocity_m_s) {
  last_track_time_ = time;
  last_track_speed_m_s_ = std::max(std::abs(left_velocity_m_s), std::abs(right_velocity_m_s));
}

std::optional<ImuWindowStatistics> SteadyStateDetector::imu_statistics() const {
  if (imu_.empty()) {
    return std::nullopt;
  }
  ImuWindowStatistics s;
  const double n = static_cast<double>(imu_.size());
  for (const ImuEntry& e : imu_) {
    s.mean_gyro_rad_s += e.gyro;
    s.mean_accel_m_s2 += e.accel;
  }
  s.mean_gyro_rad_s /= n;
  s.mean_accel_m_s2 /= n;
  Eigen::Vector3d var_gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d var_accel = Eigen::Vector3d::Zero();
  for (const ImuEntry& e : imu_) {
    var_gyro += (e.gyro - s.mean_gyro_rad_s).cwiseAbs2();
    var_accel += (e.accel - s.mean_accel_m_s2).cwiseAbs2();
  }
  s.std_gyro_rad_s = (var_gyro / n).cwiseSqrt();
  s.std_accel_m_s2 = (var_accel / n).cwiseSqrt();
  s.span_s = (imu_.back().time - imu_.front().time).to_seconds();
  return s;
}

bool SteadyStateDetector::imu_at_rest() const {
  const std::optional<ImuWindowStatistics> s = imu_statistics();
  return s && s->span_s >= options_.window_s && s->std_gyro_rad_s.maxCoeff() < options_.gyro_std_threshold_rad_s &&
         s->std_accel_m_s2.maxCoeff() < options_.accel_std_threshold_m_s2;
}

bool SteadyStateDetector::at_rest() const {
  if (imu_.empty() || !last_track_time_) {
    return false;
  }
  const double encoder_age_s = (imu_.back().time - *last_track_time_).to_seconds();
  if (std::abs(encoder_age_s) > options_.encoder_timeout_s || last_track_speed_m_s_ >= options_.track_speed_threshold_m_s) {
    return false;
  }
  return imu_at_rest();
}

}  // namespace cairn::estimation
