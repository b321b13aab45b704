#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_scan_matcher_3d.h"
#include "../support/box_room.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

using Room = cairn::testing::BoxRoom;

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
