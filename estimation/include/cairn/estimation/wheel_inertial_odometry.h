#pragma once
// Wheel-inertial odometry (thesis 5.4): fuses IMU samples and track encoder speeds into a pose and twist
// at IMU rate with low latency.
//
// Estimator. Keyframe states x_k = {p, R, v, b} of the IMU in the odometry frame are created at
// `keyframe_rate_hz` (at the first IMU sample at or after the next keyframe time). The last
// `window_size` of them form a sliding window solved with Ceres Levenberg-Marquardt over
//   - IMU preintegration residuals between consecutive states (eq. 5.1-5.3) and bias random walk (5.4),
//   - the track velocity at each state (eq. 5.5, robust Huber loss; see track_velocity_factor.h),
//     interpolated from the encoder samples around the state's time,
//   - at rest (SteadyStateDetector: IMU quiet AND both tracks stopped): a zero-velocity update on the
//     state and a zero-motion update (no rotation, no translation) to the previous state if it was also at
//     rest. Together with the preintegration they make the gyro bias (and the accelerometer bias, up to
//     the tilt coupling) observable, which is how steady state refines the biases,
//   - a prior on the oldest state. Marginalisation is APPROXIMATED: when a state leaves the window, the
//     new oldest state gets a prior at its current estimate with fixed sigmas (prior_*); the information of
//     the dropped factors is not carried over exactly (no Schur complement). The tight position/rotation
//     sigmas also fix the gauge (position and yaw are unobservable).
//
// Initialisation: gravity alignment from the first `init_static_duration_s` of IMU samples at rest
// (IMU-only test of SteadyStateDetector): roll and pitch from the mean specific force, yaw = 0, the gyro
// bias from the mean rate, the accelerometer bias 0; the base origin starts at the odometry origin.
// The first velocity comes from the newest encoder sample if it is within encoder_max_gap_s (a robot
// driving steadily on level ground has a quiet IMU too), and that state is at rest only if the encoders
// stand as well; without fresh encoders the quiet IMU is taken as rest.
// A window whose mean rate exceeds init_max_gyro_rate_rad_s does not count as rest: a robot switched on
// while turning at a constant rate has a quiet gyro too, and taking that rate as bias would make the
// estimate spin for ever.
// Until then latest() is empty and samples only feed the initialiser.
//
// Output path (no solve in it): every IMU sample extends the preintegration from the newest keyframe,
// and the published state is that keyframe's optimised state predicted through it (O(1) per sample).
// With `threaded_solver` the window is solved by a worker thread owned by this object, so add_imu()
// never waits for a solve; otherwise add_imu() solves when it creates a keyframe.
//
// Times: receive_time of both streams (they share the host clock); device_time is not used. Samples must
// arrive in time order per stream; an IMU sample not after the previous one is rejected and counted.
//
// Thread-safety: add_imu(), add_track_encoders() and the queries may be called from different threads
// (one internal mutex, held for O(1) work on the sample path); each add_* must come from one thread.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <Eigen/Core>

#include "cairn/core/measurements.h"
#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/estimation/continuous_trajectory.h"
#include "cairn/estimation/imu_preintegration.h"
#include "cairn/estimation/steady_state_detector.h"
#include "cairn/estimation/track_velocity_factor.h"

namespace cairn::estimation {

struct WheelInertialOdometryOptions {
  ImuNoiseOptions imu_noise;
  TrackVelocityOptions tracks;     // includes the IMU extrinsic T_base_imu
  SteadyStateOptions steady_state;
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.80665);  // in the odometry frame

  double keyframe_rate_hz = 10.0;        // states per second in the window; > 0
  int window_size = 10;                  // states in the sliding window; >= 2
  int max_solver_iterations = 10;        // Levenberg-Marquardt iterations per solve; >= 1
  bool threaded_solver = true;           // solve in a worker thread (false: inside add_imu)
  double init_static_duration_s = 0.5;   // at-rest IMU data needed for gravity alignment; > 0
  double init_max_gyro_rate_rad_s = 0.02;  // a quiet gyro turning faster than this is a steady turn, not
                                           // rest (MEMS biases are well below ~1 deg/s); no initialisation
  bool use_steady_state_updates = true;  // zero-velocity / zero-motion updates at rest
  double zero_velocity_sigma_m_s = 0.002;
  double zero_rotation_sigma_rad = 2e-4;
  double zero_translation_sigma_m = 1e-3;
  double encoder_max_gap_s = 0.1;          // a state farther than this from any encoder sample gets no eq. 5.5
  double prior_position_sigma_m = 1e-3;     // prior on the oldest state (approximate marginalisation)
  double prior_rotation_sigma_rad = 1e-3;
  double prior_velocity_sigma_m_s = 0.05;
  double prior_gyro_bias_sigma_rad_s = 2e-3;
  double prior_accel_bias_sigma_m_s2 = 0.05;
  double relinearise_gyro_bias_rad_s = 5e-3;   // re-integrate a preintegration when the bias moved more
  double relinearise_accel_bias_m_s2 = 0.05;
  double history_duration_s = 10.0;      // IMU-rate pose history kept for relative_pose(); > 0
};

struct OdometryState {
  Time time;                                                         // of the newest IMU sample used
  Rigid3d T_odom_base;                                               // base pose in the odometry frame
  Eigen::Vector3d linear_velocity_odom_m_s = Eigen::Vector3d::Zero();  // of the base origin, odom axes
  Eigen::Vector3d angular_velocity_base_rad_s = Eigen::Vector3d::Zero();  // bias-corrected, base axes
  ImuBias bias;                                                      // current IMU bias estimate
  bool at_rest = false;                                              // steady state at the newest keyframe
};

struct WheelInertialOdometryStats {
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_rejected = 0;     // out of order or non-finite
  std::uint64_t track_samples = 0;
  std::uint64_t track_rejected = 0;   // out of order or non-finite
  std::uint64_t keyframes = 0;
  std::uint64_t solves = 0;
  std::uint64_t rest_keyframes = 0;   // keyframes judged at rest
  double last_solve_time_s = 0.0;     // wall time of the newest solve
  int last_solve_iterations = 0;      // Levenberg-Marquardt iterations of the newest solve
  bool initialised = false;
};

class WheelInertialOdometry {
 public:
  // Throws std::invalid_argument naming the field if an option is out of range.
  explicit WheelInertialOdometry(const WheelInertialOdometryOptions& options);
  ~WheelInertialOdometry();
  WheelInertialOdometry(const WheelInertialOdometry&) = delete;
  WheelInertialOdometry& operator=(const WheelInertialOdometry&) = delete;

  // Hot path; never throws on sensor data. Returns an error (and counts it) for a rejected sample.
  Result<void> add_imu(const ImuSample& sample);
  Result<void> add_track_encoders(const TrackEncoderSample& sample);

  // Newest published state (updated by every accepted IMU sample after initialisation).
  std::optional<OdometryState> latest() const;

  // T_base(from)^-1 * T_base(to): motion of the base between two times within the pose history (IMU-rate
  // poses, refined by every window solve, interpolated linearly/slerp between samples). nullopt if a time
  // is outside the history. For the lidar-inertial odometry's relative-pose terms (thesis eq. 5.12).
  std::optional<Rigid3d> relative_pose(Time from, Time to) const;
  // T_odom_base at `time` within the history.
  std::optional<Rigid3d> pose_at(Time time) const;

  WheelInertialOdometryStats stats() const;

  // Blocks until the worker has no pending solve (returns at once without threaded_solver).
  void wait_for_solver() const;

 private:
  struct Keyframe;
  struct Window;
  void try_initialise(Time time);
  void create_keyframe(Time time, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  void publish_locked(Time time, const Eigen::Vector3d& gyro);
  void solve_once();
  void worker_loop();

  WheelInertialOdometryOptions options_;
  mutable std::mutex mutex_;
  mutable std::condition_variable solver_cv_;
  mutable std::condition_variable idle_cv_;
  bool solve_requested_ = false;
  bool solving_ = false;
  bool stop_ = false;

  std::unique_ptr<Window> window_;
  SteadyStateDetector detector_;
  std::optional<Time> last_imu_time_;
  std::optional<Time> last_track_time_;
  std::optional<OdometryState> latest_;
  ContinuousTrajectory<double> history_;  // T_odom_imu at IMU sample times
  WheelInertialOdometryStats stats_;
  std::thread worker_;
};

}  // namespace cairn::estimation
