#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cairn/estimation/lidar_inertial_odometry.h"
#include "../support/box_room.h"

namespace cairn::estimation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::int64_t kSweepNs = 200'000'000;  // a 5 Hz scanner turn

// An aggressive ride through the room: forward and sideways drift, 10 deg pitch and 5 deg roll
// oscillations at about 1 Hz (ramp edges), turning on the spot.
Rigid3d truth_at(Time t) {
  const double s = t.to_seconds();
  return Rigid3d::from_translation_rpy({-1.0 + 0.4 * s, 0.2 * std::sin(s), 1.0 + 0.05 * std::sin(3.0 * s)},
                                       5.0 * kDeg * std::sin(2.0 * std::numbers::pi * 0.8 * s),
                                       10.0 * kDeg * std::sin(2.0 * std::numbers::pi * 1.0 * s), 0.3 * s);
}

// Odometry with a 5 % scale error and a 2 deg/s heading drift, as slipping tracks give.
Rigid3d odometry_at(Time t) {
  const Rigid3d truth = truth_at(t);
  const Rigid3d start = truth_at(Time::from_ns(0));
  const Rigid3d motion = start.inverse() * truth;
  const Rigid3d drifted(1.05 * motion.translation(),
                        Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * kDeg * t.to_seconds(), Eigen::Vector3d::UnitZ())) *
                            motion.rotation());
  return start * drifted;
}

using Sweep = cairn::testing::MovingSweep;

Sweep make_sweep(const cairn::testing::BoxRoom& room, Time start) {
  return cairn::testing::scan_while_moving(room, start, kSweepNs, truth_at);
}

// Errors of the motion from the end of the first sweep (which defines the map frame: its pose comes
// from the odometry alone) to the end of each later one.
struct RunResult {
  double final_translation_error_m = 0.0;
  double final_rotation_error_deg = 0.0;
  double max_translation_error_m = 0.0;
  int registered = 0;
  double median_sweep_time_s = 0.0;
};

struct MotionError {
  double translation_m;
  double rotation_deg;
};

MotionError motion_error(const Rigid3d& estimate_first, const Rigid3d& estimate, const Rigid3d& truth_first,
                         const Rigid3d& truth) {
  const Rigid3d e = (truth_first.inverse() * truth).inverse() * (estimate_first.inverse() * estimate);
  return {e.translation().norm(), Eigen::AngleAxisd(e.rotation()).angle() / kDeg};
}

Time sweep_end(int k) { return Time::from_ns((k + 1) * kSweepNs - 1); }

RunResult run(const LidarInertialOdometryOptions& options, int sweeps, Rigid3d (*odometry_pose)(Time) = odometry_at,
              std::vector<Rigid3d>* estimates = nullptr) {
  const cairn::testing::BoxRoom room;
  LidarInertialOdometry odometry(options, [odometry_pose](Time t) { return std::optional<Rigid3d>(odometry_pose(t)); });
  RunResult r;
  Rigid3d first;
  std::vector<double> times;
  for (int k = 0; k < sweeps; ++k) {
    const Time start = Time::from_ns(k * kSweepNs);
    const Sweep sweep = make_sweep(room, start);
    LidarSweepInput input;
    input.start_time = start;
    input.end_time = sweep_end(k);
    input.points_in_base = sweep.points;
    input.time_offsets_ns = sweep.offsets_ns;
    const auto result = odometry.add_sweep(input);
    EXPECT_TRUE(result.ok()) << result.error().message;
    if (!result.ok()) return r;
    times.push_back(result->solve_time_s);
    if (estimates) estimates->push_back(result->T_local_base);
    if (k == 0) {
      first = result->T_local_base;
      continue;
    }
    r.registered += result->registered ? 1 : 0;
    const MotionError e = motion_error(first, result->T_local_base, truth_at(sweep_end(0)), truth_at(input.end_time));
    r.max_translation_error_m = std::max(r.max_translation_error_m, e.translation_m);
    r.final_translation_error_m = e.translation_m;
    r.final_rotation_error_deg = e.rotation_deg;
  }
  std::sort(times.begin(), times.end());
  r.median_sweep_time_s = times[times.size() / 2];
  return r;
}

LidarInertialOdometryOptions test_options() {
  LidarInertialOdometryOptions options;
  options.submaps.map.finest_resolution_m = 0.1;
  options.submaps.map.levels = 2;
  options.submaps.insertions_per_submap = 20;
  options.control_points_per_sweep = 2;
  return options;
}

TEST(LidarInertialOdometry, ContinuousTimeRegistrationCorrectsDriftingOdometryOnAPitchingRide) {
  constexpr int kSweeps = 10;  // 2 s
  const RunResult lio = run(test_options(), kSweeps);
  const MotionError odometry = motion_error(odometry_at(sweep_end(0)), odometry_at(sweep_end(kSweeps - 1)),
                                            truth_at(sweep_end(0)), truth_at(sweep_end(kSweeps - 1)));
  EXPECT_EQ(lio.registered, kSweeps - 1);  // every sweep after the first
  EXPECT_LT(lio.max_translation_error_m, 0.02);
  EXPECT_LT(lio.final_rotation_error_deg, 0.5);
  // The drift is real: the odometry alone is off by several times more.
  EXPECT_GT(odometry.translation_m, 0.03);
  EXPECT_GT(odometry.rotation_deg, 3.0);
  EXPECT_LT(lio.final_translation_error_m, 0.3 * odometry.translation_m);
  EXPECT_LT(lio.final_rotation_error_deg, 0.3 * odometry.rotation_deg);
  RecordProperty("median_sweep_time_s", std::to_string(lio.median_sweep_time_s));
}

// The same odometry, but its tilt wrong by a growing 2 deg/s roll about the world x axis (in the
// real odometry tilt is the accelerometer's and does not drift; here it does, so that the gravity term
// and the registration disagree and the weight decides). The angle between two "up" directions.
Rigid3d tilting_odometry_at(Time t) {
  const Rigid3d o = odometry_at(t);
  return Rigid3d(o.translation(), Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * kDeg * t.to_seconds(), Eigen::Vector3d::UnitX())) *
                                      o.rotation());
}

double tilt_between_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Vector3d up_a = a.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_b = b.conjugate() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up_a.dot(up_b), -1.0, 1.0)) / kDeg;
}

TEST(LidarInertialOdometry, GravityTermPullsTheTiltToTheOdometrysUpDirectionByItsWeight) {
  constexpr int kSweeps = 10;  // 2 s: the odometry's tilt is 4 deg off at the end
  const Time end = sweep_end(kSweeps - 1);
  std::vector<Rigid3d> without, with;
  const RunResult off = run(test_options(), kSweeps, tilting_odometry_at, &without);
  LidarInertialOdometryOptions stiff = test_options();
  stiff.gravity_weight = 1e4;
  const RunResult on = run(stiff, kSweeps, tilting_odometry_at, &with);
  ASSERT_EQ(without.size(), static_cast<std::size_t>(kSweeps));
  ASSERT_EQ(with.size(), static_cast<std::size_t>(kSweeps));
  EXPECT_EQ(off.registered, kSweeps - 1);
  EXPECT_EQ(on.registered, kSweeps - 1);
  const Eigen::Quaterniond odometry_rotation = tilting_odometry_at(end).rotation();
  // Off: the registration keeps (nearly) the true tilt, about 4 deg from the odometry's up.
  EXPECT_LT(tilt_between_deg(without.back().rotation(), truth_at(end).rotation()), 1.0);
  EXPECT_GT(tilt_between_deg(without.back().rotation(), odometry_rotation), 3.0);
  // A stiff gravity term follows the odometry's up; heading is not its business, so the registration
  // still removes the odometry's heading drift (4 deg by now).
  EXPECT_LT(tilt_between_deg(with.back().rotation(), odometry_rotation), 0.5);
  const auto yaw = [](const Eigen::Quaterniond& q) {
    const Eigen::Vector3d forward = q * Eigen::Vector3d::UnitX();
    return std::atan2(forward.y(), forward.x()) / kDeg;
  };
  EXPECT_LT(std::abs(yaw(with.back().rotation()) - yaw(truth_at(end).rotation())), 1.5);
  EXPECT_GT(std::abs(yaw(odometry_rotation) - yaw(truth_at(end).rotation())), 3.0);
}

// The discrete baseline (one pose per sweep, de-skewed by the odometry's prediction) on the same data.
// Here the odometry's rotation is exact apart from its heading drift, so de-skewing is nearly perfect
// and both variants should do equally well; the comparison that matters is on the simulator courses.
TEST(LidarInertialOdometry, DiscreteAblationRegistersOnTheSameData) {
  constexpr int kSweeps = 6;
  LidarInertialOdometryOptions discrete = test_options();
  discrete.continuous_time = false;
  const RunResult d = run(discrete, kSweeps);
  EXPECT_EQ(d.registered, kSweeps - 1);
  EXPECT_LT(d.max_translation_error_m, 0.03);
  EXPECT_LT(d.final_rotation_error_deg, 0.5);
}

TEST(LidarInertialOdometry, ProbabilityGridAblationRegistersOnTheSameData) {
  // Cartographer's matching (occupancy probabilities, residual 1 - P) instead of the TSDF: it registers
  // every sweep and corrects the odometry's heading drift, but its translation is only good to about
  // half a voxel (1 - P is lowest at the centres of hit voxels, not on the surface).
  constexpr int kSweeps = 10;
  LidarInertialOdometryOptions probability = test_options();
  probability.probability_matching = true;
  const RunResult p = run(probability, kSweeps);
  const MotionError odometry = motion_error(odometry_at(sweep_end(0)), odometry_at(sweep_end(kSweeps - 1)),
                                            truth_at(sweep_end(0)), truth_at(sweep_end(kSweeps - 1)));
  EXPECT_EQ(p.registered, kSweeps - 1);
  EXPECT_LT(p.max_translation_error_m, 0.1);
  EXPECT_LT(p.final_rotation_error_deg, 0.5 * odometry.rotation_deg);
  std::printf("probability ablation: final %.4f m %.3f deg, max %.4f m; odometry %.4f m %.3f deg\n",
              p.final_translation_error_m, p.final_rotation_error_deg, p.max_translation_error_m,
              odometry.translation_m, odometry.rotation_deg);
}

// Between control points pose_at() follows the odometry's motion (anchored at both points), so the
// 1 Hz, 10 deg pitching that a straight interpolation over a 0.2 s segment flattens is kept.
double worst_rotation_between_control_points_deg(bool odometry_shaped) {
  LidarInertialOdometryOptions options = test_options();
  options.control_points_per_sweep = 1;
  options.odometry_shaped_output = odometry_shaped;
  const cairn::testing::BoxRoom room;
  LidarInertialOdometry odometry(options, [](Time t) { return std::optional<Rigid3d>(odometry_at(t)); });
  constexpr int kSweeps = 8;
  double worst = 0.0;
  for (int k = 0; k < kSweeps; ++k) {
    const Time start = Time::from_ns(k * kSweepNs);
    const Sweep sweep = make_sweep(room, start);
    LidarSweepInput input;
    input.start_time = start;
    input.end_time = sweep_end(k);
    input.points_in_base = sweep.points;
    input.time_offsets_ns = sweep.offsets_ns;
    const auto result = odometry.add_sweep(input);
    EXPECT_TRUE(result.ok());
    if (!result.ok()) return 1e9;
    if (k < 2) continue;
    // Within the last segment, sampled every 10 ms: the rotation error of the motion from its first
    // control point a, less the time share of the error at its last point b (the registration's, the
    // same for both shapes): what is left is the shape between the points.
    const Time a = sweep_end(k - 1);
    const Time b = sweep_end(k);
    const auto at_a = odometry.pose_at(a);
    const auto at_b = odometry.pose_at(b);
    if (!at_a || !at_b) continue;
    const auto error_vector = [&](Time t, const Rigid3d& estimate) {
      const Rigid3d e = (truth_at(a).inverse() * truth_at(t)).inverse() * (at_a->inverse() * estimate);
      const Eigen::AngleAxisd angle_axis(e.rotation());
      return Eigen::Vector3d(angle_axis.angle() * angle_axis.axis());
    };
    const Eigen::Vector3d end_error = error_vector(b, *at_b);
    for (std::int64_t t = a.ns(); t <= b.ns(); t += 10'000'000) {
      const auto pose = odometry.pose_at(Time::from_ns(t));
      if (!pose) continue;
      const double alpha = static_cast<double>(t - a.ns()) / static_cast<double>((b - a).ns());
      worst = std::max(worst, (error_vector(Time::from_ns(t), *pose) - alpha * end_error).norm() / kDeg);
    }
  }
  return worst;
}

TEST(LidarInertialOdometry, PosesBetweenControlPointsFollowTheOdometrysMotion) {
  const double linear = worst_rotation_between_control_points_deg(false);
  const double shaped = worst_rotation_between_control_points_deg(true);
  RecordProperty("linear_worst_deg", std::to_string(linear));
  RecordProperty("shaped_worst_deg", std::to_string(shaped));
  EXPECT_GT(linear, 1.0) << "the pitching is fast enough for the interpolation to cut it";
  EXPECT_LT(shaped, 0.1 * linear);  // measured 0.02 deg against 1.8 deg
  EXPECT_LT(shaped, 0.2);
}

TEST(LidarInertialOdometry, AFirstSweepBeganBeforeTheOdometryStartsWhereTheOdometryDoes) {
  // The wheel-inertial odometry initialises at 0.1 s, halfway through the first sweep (a lidar
  // streaming before the IMU has rested long enough). The trajectory starts at the odometry's first
  // pose; the points before it cannot be placed and stay out of the map. A sweep wholly before it is
  // refused.
  const cairn::testing::BoxRoom room;
  const Time initialised = Time::from_ns(kSweepNs / 2);
  const auto late_odometry = [initialised](Time t) -> std::optional<Rigid3d> {
    if (t < initialised) return std::nullopt;
    return odometry_at(t);
  };
  const Sweep sweep = make_sweep(room, Time::from_ns(0));
  LidarSweepInput input;
  input.start_time = Time::from_ns(0);
  input.end_time = sweep_end(0);
  input.points_in_base = sweep.points;
  input.time_offsets_ns = sweep.offsets_ns;
  {
    LidarInertialOdometry odometry(test_options(), [](Time t) -> std::optional<Rigid3d> {
      if (t < Time::from_ns(kSweepNs * 2)) return std::nullopt;
      return odometry_at(t);
    });
    EXPECT_FALSE(odometry.add_sweep(input).ok());
    EXPECT_FALSE(odometry.started());
  }
  LidarInertialOdometry whole(test_options(), [](Time t) { return std::optional<Rigid3d>(odometry_at(t)); });
  const auto all = whole.add_sweep(input);
  ASSERT_TRUE(all.ok());
  LidarInertialOdometry odometry(test_options(), late_odometry);
  const auto r = odometry.add_sweep(input);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(odometry.started());
  EXPECT_FALSE(odometry.pose_at(initialised - Duration::milliseconds(5)).has_value());
  for (const Time t : {initialised + Duration::milliseconds(2), initialised + Duration::milliseconds(50), sweep_end(0)}) {
    const std::optional<Rigid3d> pose = odometry.pose_at(t);
    ASSERT_TRUE(pose.has_value());
    EXPECT_LT((pose->translation() - odometry_at(t).translation()).norm(), 1e-3);
    EXPECT_LT(pose->rotation().angularDistance(odometry_at(t).rotation()), 1e-3);
  }
  // About half of the sweep's points are after the odometry's start.
  EXPECT_GT(r->inserted_points, all->inserted_points / 3);
  EXPECT_LT(r->inserted_points, 2 * all->inserted_points / 3);
}

TEST(LidarInertialOdometry, RejectsMalformedSweeps) {
  LidarInertialOdometry odometry(test_options());
  const std::vector<Eigen::Vector3f> points{{1.0F, 0.0F, 0.0F}, {0.0F, 2.0F, 0.0F}};
  const std::vector<std::int64_t> one_offset{0};
  LidarSweepInput input;
  input.start_time = Time::from_ns(0);
  input.end_time = Time::from_ns(100);
  EXPECT_FALSE(odometry.add_sweep(input).ok());  // empty
  input.points_in_base = points;
  input.time_offsets_ns = one_offset;
  EXPECT_FALSE(odometry.add_sweep(input).ok());  // one offset for two points
  const std::vector<std::int64_t> offsets{0, 50};
  input.time_offsets_ns = offsets;
  input.end_time = input.start_time;
  EXPECT_FALSE(odometry.add_sweep(input).ok());  // no duration
  input.end_time = Time::from_ns(100);
  EXPECT_TRUE(odometry.add_sweep(input).ok());
  EXPECT_FALSE(odometry.add_sweep(input).ok());  // does not end after the previous sweep
  LidarInertialOdometryOptions bad = test_options();
  bad.control_points_per_sweep = 0;
  EXPECT_THROW(LidarInertialOdometry{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::estimation
