// Wheel-inertial odometry costs: the per-IMU-sample output path, one preintegration step and one
// sliding-window solve (10 keyframes at 10 Hz, 200 Hz IMU, 50 Hz encoders, robot driving and turning).
//   cairn_bench_wheel_inertial --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <cmath>

#include <benchmark/benchmark.h>

#include "cairn/estimation/imu_preintegration.h"
#include "cairn/estimation/wheel_inertial_odometry.h"

namespace {

using cairn::Time;
using namespace cairn::estimation;

constexpr double kImuRate_hz = 200.0;

// A robot at rest for 1 s, then turning at a slowly varying rate while driving forward at 0.5 m/s
// (readings consistent to first order; the numbers here are about cost, not accuracy).
struct FakeRobot {
  int k = 0;
  cairn::ImuSample next_imu() {
    const double t = k / kImuRate_hz;
    ++k;
    const bool moving = t > 1.0;
    const double yaw_rate = moving ? 0.3 * std::sin(t) : 0.0;
    cairn::ImuSample s;
    s.receive_time = Time::from_seconds(t);
    s.angular_velocity_rad_s = Eigen::Vector3d(0.001 * std::sin(7 * t), 0.002, yaw_rate + 0.003);
    s.linear_acceleration_m_s2 = Eigen::Vector3d(0.0, moving ? yaw_rate * 0.5 : 0.0, 9.80665);
    return s;
  }
  cairn::TrackEncoderSample encoder_at(double t) const {
    cairn::TrackEncoderSample e;
    e.receive_time = Time::from_seconds(t);
    e.left_velocity_m_s = t > 1.0 ? 0.5 : 0.0;
    e.right_velocity_m_s = e.left_velocity_m_s;
    return e;
  }
  void feed(WheelInertialOdometry& wio) {
    const cairn::ImuSample s = next_imu();
    if (k % 4 == 0) {
      (void)wio.add_track_encoders(encoder_at(s.receive_time.to_seconds() - 0.0005));
    }
    (void)wio.add_imu(s);
  }
};

void BM_PreintegrationStep(benchmark::State& state) {
  ImuPreintegration pre(ImuNoiseOptions{}, ImuBias{}, Time(), Eigen::Vector3d(0.1, 0.2, 0.3),
                        Eigen::Vector3d(0.1, 0.0, 9.8));
  std::int64_t ns = 0;
  for (auto _ : state) {
    ns += 5'000'000;
    benchmark::DoNotOptimize(pre.integrate(Time::from_ns(ns), Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.1, 0.0, 9.8)));
    if (pre.sample_count() > 1000) {
      pre = ImuPreintegration(ImuNoiseOptions{}, ImuBias{}, Time::from_ns(ns), Eigen::Vector3d(0.1, 0.2, 0.3),
                              Eigen::Vector3d(0.1, 0.0, 9.8));
    }
  }
}
BENCHMARK(BM_PreintegrationStep);

// add_imu() + latest() without keyframes (the output path alone; solves run elsewhere).
void BM_ImuSampleOutputPath(benchmark::State& state) {
  WheelInertialOdometryOptions options;
  options.threaded_solver = false;
  options.keyframe_rate_hz = 1e-6;  // no keyframe after the first one
  WheelInertialOdometry wio(options);
  FakeRobot robot;
  while (!wio.latest()) {
    robot.feed(wio);
  }
  for (auto _ : state) {
    robot.feed(wio);
    benchmark::DoNotOptimize(wio.latest());
  }
}
BENCHMARK(BM_ImuSampleOutputPath);

// One window solve (reported as manual time: the solver's wall time per keyframe).
void BM_WindowSolve(benchmark::State& state) {
  WheelInertialOdometryOptions options;
  options.threaded_solver = false;
  options.window_size = static_cast<int>(state.range(0));
  WheelInertialOdometry wio(options);
  FakeRobot robot;
  for (int i = 0; i < 400; ++i) {
    robot.feed(wio);  // rest, initialise, fill the window
  }
  for (auto _ : state) {
    const std::uint64_t solves = wio.stats().solves;
    while (wio.stats().solves == solves) {
      robot.feed(wio);
    }
    state.SetIterationTime(wio.stats().last_solve_time_s);
  }
}
BENCHMARK(BM_WindowSolve)->Arg(10)->Arg(20)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
