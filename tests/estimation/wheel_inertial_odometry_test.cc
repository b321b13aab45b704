#include "cairn/estimation/wheel_inertial_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/estimation/so3.h"
#include "synthetic_motion.h"

namespace cairn::estimation {
namespace {

using testing::SyntheticTrajectory;

constexpr double kTwoPi = 6.283185307179586;
constexpr double kRestStart_s = 3.0;   // driving starts here
constexpr double kDriveEnd_s = 15.0;   // and is over here
constexpr double kDuration_s = 23.0;
constexpr double kRamp_s = 2.0;
constexpr double kSpeed_m_s = 1.0;
constexpr double kImuRate_hz = 200.0;
constexpr double kEncoderRate_hz = 50.0;
constexpr double kHalfTrack_m = 0.3;

// 0 at rest, smooth ramps to 1 while driving.
double envelope(double t) {
  auto smooth = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : x * x * (3 - 2 * x); };
  return smooth((t - kRestStart_s) / kRamp_s) * smooth((kDriveEnd_s - t) / kRamp_s);
}
double envelope_rate(double t) {
  auto smooth = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : x * x * (3 - 2 * x); };
  auto smooth_rate = [](double x) { return x <= 0 || x >= 1 ? 0.0 : 6 * x * (1 - x); };
  const double a = (t - kRestStart_s) / kRamp_s;
  const double b = (kDriveEnd_s - t) / kRamp_s;
  return (smooth_rate(a) * smooth(b) - smooth(a) * smooth_rate(b)) / kRamp_s;
}

// A tracked robot: forward only (non-holonomic), pitching and rolling on rough ground, turning.
testing::BodyMotion drive_motion() {
  testing::BodyMotion m;
  m.angular_velocity_rad_s = [](double t) -> Eigen::Vector3d {
    return envelope(t) * Eigen::Vector3d(0.3 * std::sin(kTwoPi * 0.5 * t), 0.4 * std::sin(kTwoPi * 0.3 * t + 1.0),
                                         0.25 * std::sin(kTwoPi * 0.1 * t));
  };
  m.velocity_m_s = [](double t) { return Eigen::Vector3d(kSpeed_m_s * envelope(t), 0.0, 0.0); };
  m.velocity_rate_m_s2 = [](double t) { return Eigen::Vector3d(kSpeed_m_s * envelope_rate(t), 0.0, 0.0); };
  return m;
}

struct SensorNoise {
  ImuNoiseOptions imu;
  Eigen::Vector3d gyro_bias_before = Eigen::Vector3d(0.004, -0.003, 0.005);
  Eigen::Vector3d gyro_bias_after = Eigen::Vector3d(0.002, 0.001, -0.006);  // step at bias_step_s
  double bias_step_s = 16.0;  // during the final rest (a step while driving is unobservable in yaw)
  Eigen::Vector3d accel_bias = Eigen::Vector3d(0.03, -0.02, 0.04);
  double encoder_noise_m_s = 0.02;  // while moving (stopped tracks read exactly zero)
};

Eigen::Vector3d true_gyro_bias(const SensorNoise& n, double t) {
  return t < n.bias_step_s ? n.gyro_bias_before : n.gyro_bias_after;
}

WheelInertialOdometryOptions test_options(bool threaded) {
  WheelInertialOdometryOptions o;
  o.threaded_solver = threaded;
  return o;
}

struct RunResult {
  std::vector<OdometryState> states;  // one per IMU sample after initialisation
  std::vector<double> latency_s;      // add_imu() to latest() showing the sample
  WheelInertialOdometryStats stats;
  std::vector<double> rpe_translation_m;  // over 0.5 s windows while driving (relative_pose vs truth)
  std::vector<double> rpe_rotation_rad;
  Eigen::Vector3d max_gyro_bias_error_rad_s = Eigen::Vector3d::Zero();
};

// Feeds noisy IMU (200 Hz) and encoder (50 Hz) readings of `truth` until `until_s`.
RunResult run(const SyntheticTrajectory& truth, const SensorNoise& noise, const WheelInertialOdometryOptions& options,
              double until_s, bool pace) {
  WheelInertialOdometry wio(options);
  std::mt19937 rng(42);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto randn3 = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)); };
  const double gyro_sigma = noise.imu.gyro_noise_density_rad_s_sqrt_hz * std::sqrt(kImuRate_hz);
  const double accel_sigma = noise.imu.accel_noise_density_m_s2_sqrt_hz * std::sqrt(kImuRate_hz);
  RunResult result;
  const int imu_count = static_cast<int>(until_s * kImuRate_hz);
  int encoder_index = 0;
  for (int k = 0; k <= imu_count; ++k) {
    const double t = k / kImuRate_hz;
    // Encoder samples up to this time, offset by 1 ms from the IMU grid.
    while (true) {
      const double te = encoder_index / kEncoderRate_hz + 0.001;
      if (te > t) {
        break;
      }
      const double s = kSpeed_m_s * envelope(te);
      const double yaw_rate = drive_motion().angular_velocity_rad_s(te).z();
      const double n = s > 0 ? noise.encoder_noise_m_s : 0.0;
      TrackEncoderSample e;
      e.receive_time = Time::from_seconds(te);
      e.left_velocity_m_s = s - yaw_rate * kHalfTrack_m + n * gauss(rng);
      e.right_velocity_m_s = s + yaw_rate * kHalfTrack_m + n * gauss(rng);
      EXPECT_TRUE(wio.add_track_encoders(e).ok());
      ++encoder_index;
    }
    ImuSample sample;
    sample.receive_time = Time::from_seconds(t);
    sample.angular_velocity_rad_s = truth.gyro(t) + true_gyro_bias(noise, t) + gyro_sigma * randn3();
    sample.linear_acceleration_m_s2 = truth.accel(t) + noise.accel_bias + accel_sigma * randn3();
    const auto start = std::chrono::steady_clock::now();
    EXPECT_TRUE(wio.add_imu(sample).ok());
    const std::optional<OdometryState> state = wio.latest();
    const auto end = std::chrono::steady_clock::now();
    if (state) {
      EXPECT_EQ(state->time, sample.receive_time);
      result.latency_s.push_back(std::chrono::duration<double>(end - start).count());
      result.states.push_back(*state);
    }
    if (pace) {
      std::this_thread::sleep_for(std::chrono::microseconds(250));
    }
    // Relative poses over 0.5 s that ended 1 s ago (refined by the window solves since).
    if (k % 20 == 0 && t > kRestStart_s + 2.0 && t < kDriveEnd_s) {
      const double t1 = t - 1.0;
      const double t0 = t1 - 0.5;
      const std::optional<Rigid3d> estimated = wio.relative_pose(Time::from_seconds(t0), Time::from_seconds(t1));
      if (estimated) {
        const testing::TrueState& a = truth.state(t0);
        const testing::TrueState& b = truth.state(t1);
        const Eigen::Quaterniond dq_true = a.rotation.conjugate() * b.rotation;
        const Eigen::Vector3d dp_true = a.rotation.conjugate() * (b.position - a.position);
        result.rpe_translation_m.push_back((estimated->translation() - dp_true).norm());
        result.rpe_rotation_rad.push_back(estimated->rotation().angularDistance(dq_true));
      }
    }
  }
  wio.wait_for_solver();
  result.stats = wio.stats();
  return result;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) {
    return NAN;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

const SyntheticTrajectory& drive_truth() {
  static const SyntheticTrajectory truth(drive_motion(), kDuration_s + 0.1, 2e-4);
  return truth;
}

RunResult full_drive() { return run(drive_truth(), SensorNoise{}, test_options(false), kDuration_s, false); }

// One run (a 23 s drive: rest, 12 s of driving while pitching, rolling and turning, rest) checks both
// the drift bound and the bias refinement at the final rest.
TEST(WheelInertialOdometry, DriftStaysBoundedAndFinalRestRefinesChangedGyroBias) {
  const RunResult r = full_drive();
  ASSERT_FALSE(r.states.empty());
  const OdometryState& last = r.states.back();
  const testing::TrueState& truth = drive_truth().state(kDuration_s);
  const double error_m = (last.T_odom_base.translation() - truth.position).norm();
  const double distance_m = kSpeed_m_s * (kDriveEnd_s - kRestStart_s - kRamp_s);  // about 10 m
  const double yaw_error_rad = last.T_odom_base.rotation().angularDistance(truth.rotation);
  std::printf("final position error %.3f m over %.1f m (%.2f %%), rotation error %.4f rad\n", error_m, distance_m,
              100.0 * error_m / distance_m, yaw_error_rad);
  std::printf("RPE over 0.5 s: translation median %.4f p95 %.4f max %.4f m; rotation median %.5f max %.5f rad\n",
              percentile(r.rpe_translation_m, 0.5), percentile(r.rpe_translation_m, 0.95),
              percentile(r.rpe_translation_m, 1.0), percentile(r.rpe_rotation_rad, 0.5),
              percentile(r.rpe_rotation_rad, 1.0));
  // Bound: 2 % of the distance driven (encoder noise 2 cm/s, accelerometer bias 0.04 m/s², gyro bias step).
  EXPECT_LT(error_m, 0.02 * distance_m);
  EXPECT_LT(yaw_error_rad, 0.02);
  EXPECT_LT(percentile(r.rpe_translation_m, 0.5), 0.02);
  EXPECT_EQ(r.stats.imu_rejected, 0U);
  EXPECT_GT(r.stats.solves, 190U);

  // The gyro bias stepped during the final rest; steady-state updates must find the new value.
  const SensorNoise noise;
  EXPECT_TRUE(last.at_rest);
  const Eigen::Vector3d error = last.bias.gyro_rad_s - noise.gyro_bias_after;
  const Eigen::Vector3d step = noise.gyro_bias_after - noise.gyro_bias_before;
  std::printf("gyro bias error after final rest: %.5f %.5f %.5f rad/s (bias step %.4f rad/s)\n", error.x(), error.y(),
              error.z(), step.norm());
  EXPECT_LT(error.cwiseAbs().maxCoeff(), 5e-4);
  EXPECT_GT(r.stats.rest_keyframes, 60U);
}

TEST(WheelInertialOdometry, GravityAlignsFromStaticStartWithTiltedImu) {
  const Eigen::Quaterniond tilt = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())) *
                                  Eigen::Quaterniond(Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()));
  const SyntheticTrajectory truth(drive_motion(), 2.0, 2e-4, tilt);
  SensorNoise noise;
  noise.accel_bias.setZero();
  const RunResult r = run(truth, noise, test_options(false), 1.5, false);
  ASSERT_FALSE(r.states.empty());
  // No estimate before the required at-rest data (0.5 s).
  EXPECT_GE(r.states.front().time, Time::from_seconds(0.5));
  const Eigen::Vector3d up_estimated = r.states.back().T_odom_base.rotation().conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_true = tilt.conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_estimated.dot(up_true))), 2e-3);
  EXPECT_LT((r.states.back().bias.gyro_rad_s - noise.gyro_bias_before).norm(), 1e-3);
  EXPECT_LT(r.states.back().T_odom_base.translation().norm(), 0.01);
}

TEST(WheelInertialOdometry, ASteadyTurnAtStartUpIsNotTakenForRestAndGyroBias) {
  // Switched on while turning in place at 60 deg/s for 2 s, then at rest: the turning gyro is as quiet
  // as a resting one, but its rate is no bias. The odometry initialises only once at rest, with a small
  // bias, and its heading then stays put.
  WheelInertialOdometry wio(test_options(false));
  const double turn_rad_s = 60.0 * M_PI / 180.0;
  bool initialised_while_turning = false;
  for (int i = 0; i < 1600; ++i) {  // 4 s at 400 Hz
    const double t = 1.0 + i / 400.0;
    ImuSample s;
    s.receive_time = Time::from_seconds(t);
    s.angular_velocity_rad_s = Eigen::Vector3d(0, 0, t < 3.0 ? turn_rad_s : 0.0);
    s.linear_acceleration_m_s2 = Eigen::Vector3d(0, 0, 9.80665);
    ASSERT_TRUE(wio.add_imu(s).ok());
    if (i % 4 == 0) {
      TrackEncoderSample e;
      e.receive_time = s.receive_time;
      const double v = t < 3.0 ? 0.3 : 0.0;  // opposite track speeds: turning in place
      e.left_velocity_m_s = -v;
      e.right_velocity_m_s = v;
      ASSERT_TRUE(wio.add_track_encoders(e).ok());
    }
    if (t < 3.0 && wio.latest()) initialised_while_turning = true;
  }
  EXPECT_FALSE(initialised_while_turning);
  const std::optional<OdometryState> last = wio.latest();
  ASSERT_TRUE(last.has_value());
  EXPECT_LT(last->bias.gyro_rad_s.norm(), 0.01);
  EXPECT_LT(Eigen::AngleAxisd(last->T_odom_base.rotation()).angle(), 0.01);  // no spin after initialisation
}

TEST(WheelInertialOdometry, SwitchedOnWhileDrivingSteadilyStartsAtTheEncodersSpeed) {
  // Switched on while driving straight at 0.5 m/s on level ground: the IMU is as quiet as at rest (no
  // acceleration, no turn), so it initialises, but the robot moves. The first state takes the encoders'
  // speed and is not a rest state; the odometry then follows the drive from its first pose on. Taking
  // the quiet IMU for rest would pin it to the start, 0.5 m/s too slow.
  const double speed_m_s = 0.5;
  for (const bool with_encoders : {true, false}) {
    SCOPED_TRACE(with_encoders ? "with encoders" : "IMU only");
    WheelInertialOdometry wio(test_options(false));
    std::optional<OdometryState> first;
    for (int i = 0; i < 1200; ++i) {  // 3 s at 400 Hz
      const double t = 1.0 + i / 400.0;
      if (with_encoders && i % 4 == 0) {
        TrackEncoderSample e;
        e.receive_time = Time::from_seconds(t);
        e.left_velocity_m_s = speed_m_s;
        e.right_velocity_m_s = speed_m_s;
        ASSERT_TRUE(wio.add_track_encoders(e).ok());
      }
      ImuSample s;
      s.receive_time = Time::from_seconds(t);
      s.angular_velocity_rad_s = Eigen::Vector3d::Zero();
      s.linear_acceleration_m_s2 = Eigen::Vector3d(0, 0, 9.80665);
      ASSERT_TRUE(wio.add_imu(s).ok());
      if (!first) first = wio.latest();
    }
    ASSERT_TRUE(first.has_value());
    const std::optional<OdometryState> last = wio.latest();
    ASSERT_TRUE(last.has_value());
    const double travelled_m = (last->T_odom_base.translation() - first->T_odom_base.translation()).x();
    const double elapsed_s = (last->time - first->time).to_seconds();
    if (with_encoders) {
      EXPECT_NEAR(first->linear_velocity_odom_m_s.x(), speed_m_s, 1e-6);
      EXPECT_EQ(wio.stats().rest_keyframes, 0u);
      EXPECT_NEAR(travelled_m, speed_m_s * elapsed_s, 0.02 * speed_m_s * elapsed_s);
    } else {
      // Nothing tells it the robot moves: a quiet IMU is rest.
      EXPECT_NEAR(first->linear_velocity_odom_m_s.norm(), 0.0, 1e-9);
      EXPECT_LT(std::abs(travelled_m), 0.01);
    }
  }
}

TEST(WheelInertialOdometry, PublishesEachImuSampleWithLowLatencyWhileSolving) {
  const RunResult r = run(drive_truth(), SensorNoise{}, test_options(true), 8.0, true);
  ASSERT_GT(r.latency_s.size(), 1000U);
  const double p50 = percentile(r.latency_s, 0.5);
  const double p99 = percentile(r.latency_s, 0.99);
  std::printf("add_imu -> latest(): p50 %.1f us, p99 %.1f us, max %.1f us over %zu samples; %llu solves, last %.2f ms\n",
              p50 * 1e6, p99 * 1e6, percentile(r.latency_s, 1.0) * 1e6, r.latency_s.size(),
              static_cast<unsigned long long>(r.stats.solves), r.stats.last_solve_time_s * 1e3);
  EXPECT_LT(p99, 5e-3);  // goal 1 ms; generous bound against a loaded test machine
  EXPECT_GT(r.stats.solves, 10U);
}

TEST(WheelInertialOdometry, RejectsOutOfOrderAndNonFiniteSamples) {
  WheelInertialOdometry wio(test_options(false));
  ImuSample s;
  s.receive_time = Time::from_seconds(1.0);
  s.linear_acceleration_m_s2 = Eigen::Vector3d(0, 0, 9.8);
  EXPECT_TRUE(wio.add_imu(s).ok());
  EXPECT_FALSE(wio.add_imu(s).ok());
  s.receive_time = Time::from_seconds(1.1);
  s.angular_velocity_rad_s.x() = NAN;
  EXPECT_FALSE(wio.add_imu(s).ok());
  TrackEncoderSample e;
  e.receive_time = Time::from_seconds(1.0);
  e.left_velocity_m_s = INFINITY;
  EXPECT_FALSE(wio.add_track_encoders(e).ok());
  EXPECT_EQ(wio.stats().imu_rejected, 2U);
  EXPECT_EQ(wio.stats().track_rejected, 1U);
  EXPECT_FALSE(wio.latest());
}

TEST(WheelInertialOdometry, RejectsInvalidOptions) {
  WheelInertialOdometryOptions o;
  o.window_size = 1;
  EXPECT_THROW(WheelInertialOdometry{o}, std::invalid_argument);
  o = WheelInertialOdometryOptions{};
  o.keyframe_rate_hz = 0.0;
  EXPECT_THROW(WheelInertialOdometry{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::estimation
