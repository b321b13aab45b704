#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_scan_matcher_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Box {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
};

// Slab test: [t_enter, t_exit] of the ray inside the box (t_enter > t_exit: miss).
std::pair<double, double> slab(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d[a];
    double ta = (b.min[a] - o[a]) * inv;
    double tb = (b.max[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

// A 8 m x 6 m x 3 m room with a pillar, a low crate and a table-high block: constrains all six DOF.
struct Room {
  Box interior{{-4.0, -3.0, 0.0}, {4.0, 3.0, 3.0}};
  std::vector<Box> obstacles{{{1.0, 0.5, 0.0}, {1.6, 1.1, 3.0}},
                             {{-2.5, -2.0, 0.0}, {-1.5, -1.2, 0.8}},
                             {{-1.0, 1.8, 0.0}, {0.4, 3.0, 1.1}}};

  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t = slab(interior, o, d).second;
    for (const Box& b : obstacles) {
      const auto [enter, exit] = slab(b, o, d);
      if (enter <= exit && enter > 0.0) t = std::min(t, enter);
    }
    return t;
  }

  // A 32-ring scanner (+-25 deg) at T_world_sensor; points in the sensor frame.
  std::vector<Eigen::Vector3d> scan(const Rigid3d& T_world_sensor, double azimuth_step_deg) const {
    std::vector<Eigen::Vector3d> points;
    for (int ring = 0; ring < 32; ++ring) {
      const double el = (-25.0 + 50.0 * ring / 31.0) * kDeg;
      for (double az = 0.0; az < 360.0; az += azimuth_step_deg) {
        const Eigen::Vector3d d_sensor(std::cos(el) * std::cos(az * kDeg), std::cos(el) * std::sin(az * kDeg), std::sin(el));
        const Eigen::Vector3d d_world = T_world_sensor.rotation() * d_sensor;
        const double t = cast(T_world_sensor.translation(), d_world);
        if (t > 0.3 && t < 30.0) points.push_back(d_sensor * t);
      }
    }
    return points;
  }
};

MultiResolutionTsdf3d build_map(const Room& room, int levels) {
  MultiResolutionTsdf3dOptions options;
  options.finest_resolution_m = 0.1;
  options.levels = levels;
  options.level_scale = 3.0;
  options.relative_truncation = 3.0;
  MultiResolutionTsdf3d map(options);
  TsdfRangeInserter3d inserter({});
  for (const Rigid3d& T : {Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0),
                           Rigid3d::from_translation_rpy({-1.5, 0.5, 1.2}, 0.0, 0.1, 0.5)}) {
    const std::vector<Eigen::Vector3d> local = room.scan(T, 0.5);
    std::vector<Eigen::Vector3d> world;
    for (const Eigen::Vector3d& p : local) world.push_back(T * p);
    const Eigen::Vector3d origin = T.translation();
    map.insert(inserter, world, {&origin, 1}, {});
  }
  return map;
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.inverse() * b).angle() / kDeg;
}

TEST(TsdfScanMatcher3d, MultiResolutionMapRecoversAKnownOffsetOfThirtyCentimetresAndTenDegrees) {
  const Room room;
  const MultiResolutionTsdf3d map = build_map(room, 2);
  const Rigid3d truth = Rigid3d::from_translation_rpy({0.4, -0.3, 1.1}, 2.0 * kDeg, -1.0 * kDeg, 20.0 * kDeg);
  const std::vector<Eigen::Vector3d> points = room.scan(truth, 2.0);
  const Rigid3d seed = Rigid3d::from_translation_rpy({0.4 + 0.3, -0.3 - 0.2, 1.1 + 0.1}, 4.0 * kDeg, 1.0 * kDeg,
                                                     30.0 * kDeg);
  TsdfScanMatcher3dOptions options;
  options.huber_scale_m = 0.1;
  const auto match = TsdfScanMatcher3d(options).match(map, points, seed);
  ASSERT_TRUE(match.ok()) << match.error().message;
  const double translation_error = (match->T_map_sensor.translation() - truth.translation()).norm();
  const double rotation_error = angle_deg(match->T_map_sensor.rotation(), truth.rotation());
  EXPECT_LT(translation_error, 0.02) << "iterations " << match->iterations;
  EXPECT_LT(rotation_error, 0.3);
  EXPECT_LT(match->final_cost, match->initial_cost);
  EXPECT_GT(match->finest_level_points_at_solution, points.size() / 2);  // converged onto the fine level
}

TEST(TsdfScanMatcher3d, RecoversTheOffsetFromTheCoarseLevelAloneAndRefinesNearTheSolutionOnTheFineOne) {
  const Room room;
  const Rigid3d truth = Rigid3d::from_translation_rpy({-0.5, 0.2, 1.0}, 0.0, 0.0, -40.0 * kDeg);
  const std::vector<Eigen::Vector3d> points = room.scan(truth, 2.0);
  TsdfScanMatcher3dOptions options;
  options.huber_scale_m = 0.1;
  // Coarse level only (0.3 m voxels): wide basin, the offset is recovered to within a few centimetres.
  MultiResolutionTsdf3dOptions coarse_options{0.3, 1, 3.0, 3.0};
  MultiResolutionTsdf3d coarse(coarse_options);
  {
    const Rigid3d T = Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0);
    const std::vector<Eigen::Vector3d> local = room.scan(T, 0.5);
    std::vector<Eigen::Vector3d> world;
    for (const Eigen::Vector3d& p : local) world.push_back(T * p);
    const Eigen::Vector3d origin = T.translation();
    coarse.insert(TsdfRangeInserter3d({}), world, {&origin, 1}, {});
  }
  const Rigid3d far_seed = Rigid3d::from_translation_rpy({-0.2, 0.0, 1.1}, 0.0, 0.0, -30.0 * kDeg);
  const auto coarse_match = TsdfScanMatcher3d(options).match(coarse, points, far_seed);
  ASSERT_TRUE(coarse_match.ok()) << coarse_match.error().message;
  EXPECT_LT((coarse_match->T_map_sensor.translation() - truth.translation()).norm(), 0.08);
  EXPECT_LT(angle_deg(coarse_match->T_map_sensor.rotation(), truth.rotation()), 1.0);
  // Fine level only, seeded close: precise.
  const MultiResolutionTsdf3d fine = build_map(room, 1);
  const Rigid3d near_seed = Rigid3d::from_translation_rpy({-0.45, 0.25, 1.02}, 0.0, 0.0, -38.0 * kDeg);
  const auto fine_match = TsdfScanMatcher3d(options).match(fine, points, near_seed);
  ASSERT_TRUE(fine_match.ok()) << fine_match.error().message;
  EXPECT_LT((fine_match->T_map_sensor.translation() - truth.translation()).norm(), 0.02);
  EXPECT_LT(angle_deg(fine_match->T_map_sensor.rotation(), truth.rotation()), 0.3);
}

TEST(TsdfScanMatcher3d, RefusesASeedOutsideTheMap) {
  const Room room;
  const MultiResolutionTsdf3d map = build_map(room, 2);
  const std::vector<Eigen::Vector3d> points = room.scan(Rigid3d::from_translation_rpy({0, 0, 1}, 0, 0, 0), 4.0);
  const auto match = TsdfScanMatcher3d({}).match(map, points, Rigid3d::from_translation_rpy({100, 0, 0}, 0, 0, 0));
  ASSERT_FALSE(match.ok());
  EXPECT_NE(match.error().message.find("known map voxels"), std::string::npos);
  EXPECT_FALSE(TsdfScanMatcher3d({}).match(map, {}, Rigid3d::identity()).ok());
  TsdfScanMatcher3dOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(TsdfScanMatcher3d{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
