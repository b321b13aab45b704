#pragma once
// Steady-state (robot at rest) detection for the wheel-inertial odometry (thesis 5.4: "both IMU and
// odometry indicate no motion"). At rest means, over the last `window_s` of IMU samples, the standard
// deviation of every gyro axis and of every accelerometer axis is below its threshold, the window is
// filled, AND the newest track encoder sample is recent (within `encoder_timeout_s`) with both track
// speeds below `track_speed_threshold_m_s`. Without encoder data the detector never reports rest, unless
// the IMU-only query is used (initialisation does, before encoders may have arrived).
//
// Not thread-safe. add_* are O(1) amortised; the queries are O(samples in the window).

#include <deque>
#include <optional>

#include <Eigen/Core>

#include "cairn/core/time.h"

namespace cairn::estimation {

struct SteadyStateOptions {
  double window_s = 0.3;                      // IMU history judged; > 0
  double gyro_std_threshold_rad_s = 0.01;     // per axis
  double accel_std_threshold_m_s2 = 0.1;      // per axis
  double track_speed_threshold_m_s = 0.01;    // |left| and |right| below this
  double encoder_timeout_s = 0.2;             // newest encoder sample older than this: unknown, not at rest
};

struct ImuWindowStatistics {
  Eigen::Vector3d mean_gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_accel_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_accel_m_s2 = Eigen::Vector3d::Zero();
  double span_s = 0.0;  // time from the oldest to the newest sample in the window
};

class SteadyStateDetector {
 public:
  // Throws std::invalid_argument if window_s is not > 0.
  explicit SteadyStateDetector(const SteadyStateOptions& options);

  void add_imu(Time time, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);
  void add_tracks(Time time, double left_velocity_m_s, double right_velocity_m_s);

  // Statistics of the IMU samples in the window ending at the newest sample (nullopt if none).
  std::optional<ImuWindowStatistics> imu_statistics() const;
  // IMU condition only (window filled and quiet).
  bool imu_at_rest() const;
  // IMU and encoder conditions, judged at the newest IMU sample's time.
  bool at_rest() const;

 private:
  struct ImuEntry {
    Time time;
    Eigen::Vector3d gyro;
    Eigen::Vector3d accel;
  };
  SteadyStateOptions options_;
  std::deque<ImuEntry> imu_;
  std::optional<Time> last_track_time_;
  double last_track_speed_m_s_ = 0.0;  // max(|left|, |right|)
};

}  // namespace cairn::estimation
