#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "cairn/mapping/constraint_search/branch_and_bound_matcher_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"
#include "../support/box_room.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Room = cairn::testing::BoxRoom;

double angle_error(const Rigid3d& a, const Rigid3d& b) {
  return Eigen::AngleAxisd(a.rotation().inverse() * b.rotation()).angle();
}

// The submap: the box room seen from a few poses, as a two-level map (0.1 m and 0.3 m voxels).
MultiResolutionTsdf3d build_map(const Room& room) {
  MultiResolutionTsdf3d map({0.1, 2, 3.0, 3.0});
  const TsdfRangeInserter3d inserter({});
  for (const Rigid3d& T : {Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0),
                           Rigid3d::from_translation_rpy({-2.5, 1.0, 1.2}, 0.0, 0.05, 0.8),
                           Rigid3d::from_translation_rpy({2.5, -1.5, 0.9}, 0.03, 0.0, -2.0)}) {
    const std::vector<Eigen::Vector3d> local = room.scan(T, 0.5);
    std::vector<Eigen::Vector3d> world;
    world.reserve(local.size());
    for (const Eigen::Vector3d& p : local) world.push_back(T * p);
    const Eigen::Vector3d origin = T.translation();
    map.insert(inserter, world, {&origin, 1}, {});
  }
  return map;
}

// A scan thinned to about `count` points (every n-th beam), as a loop-closure search would use.
std::vector<Eigen::Vector3d> thinned_scan(const Room& room, const Rigid3d& T, std::size_t count) {
  const std::vector<Eigen::Vector3d> all = room.scan(T, 1.0);
  std::vector<Eigen::Vector3d> out;
  const std::size_t stride = std::max<std::size_t>(1, all.size() / count);
  for (std::size_t i = 0; i < all.size(); i += stride) out.push_back(all[i]);
  return out;
}

// Acceptance threshold for these maps: with a projective TSDF at 0.1 m voxels the scan of the true
// pose scores about 0.09 m (nearest-voxel lookups, oblique rays) and a scan of another scene about
// 0.25 m, so the default 0.05 m would reject true matches here.
constexpr double kThreshold = 0.13;
// Verification threshold (RMS of the interpolated TSDF at the final pose): a few cm for a true match.
constexpr double kVerifiedRms = 0.06;

Rigid3d displaced(const Rigid3d& T, const Eigen::Vector3d& offset, double yaw_rad) {
  return Rigid3d(T.translation() + offset,
                 Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())) * T.rotation());
}

class RoomSubmap3d : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { map_ = new MultiResolutionTsdf3d(build_map(Room{})); }
  static void TearDownTestSuite() {
    delete map_;
    map_ = nullptr;
  }
  static MultiResolutionTsdf3d* map_;
  Room room_;
};
MultiResolutionTsdf3d* RoomSubmap3d::map_ = nullptr;

// Small windows so the exhaustive reference stays cheap; depths 2 and 5 exercise windows that are and
// are not a multiple of the top node size.
TEST_F(RoomSubmap3d, BranchAndBoundFindsTheSameOptimumAsExhaustiveSearch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const int depth : {2, 5}) {
    BranchAndBoundMatcher3dOptions options;
    options.linear_search_window_xy_m = 0.3;
    options.linear_search_window_z_m = 0.2;
    options.angular_search_window_deg = 4.0;
    options.angular_step_deg = 2.0;
    options.depth = depth;
    options.prune_with_acceptance_threshold = false;  // find the optimum even when it is not accepted
    options.refine = false;
    const BranchAndBoundMatcher3d matcher(*map_, options);
    for (int trial = 0; trial < 3; ++trial) {
      const Rigid3d truth =
          Rigid3d::from_translation_rpy({2.0 * u(rng), 1.5 * u(rng), 1.0 + 0.3 * u(rng)}, 0.0, 0.0, std::numbers::pi * u(rng));
      const auto points = thinned_scan(room_, truth, 400);
      const Rigid3d guess = displaced(truth, {0.25 * u(rng), 0.25 * u(rng), 0.1 * u(rng)}, 3.0 * kDeg * u(rng));
      const auto bnb = matcher.match(points, guess);
      const auto exhaustive = matcher.match_exhaustive(points, guess);
      ASSERT_TRUE(bnb.ok() && exhaustive.ok());
      EXPECT_EQ(bnb->score, exhaustive->score) << "depth " << depth << " trial " << trial;
      EXPECT_LT(bnb->leaves_evaluated, exhaustive->leaves_evaluated);
      EXPECT_EQ(exhaustive->leaves_evaluated, 7U * 7U * 5U * 5U);
      // Ties aside, both name the same leaf; at least the B&B leaf must score the optimum.
      const auto voxels = discretize_scan(points, bnb->T_submap_sensor_discrete, matcher.pyramid().resolution_m());
      EXPECT_NEAR(matcher.pyramid().mean_value(0, voxels, Eigen::Vector3i::Zero()), exhaustive->score, 1e-6);
    }
  }
}

TEST_F(RoomSubmap3d, FindsAndRefinesALargeDisplacement) {
  const Rigid3d truth = Rigid3d::from_translation_rpy({0.6, -0.4, 1.1}, 1.5 * kDeg, -1.0 * kDeg, 0.7);
  const auto points = thinned_scan(room_, truth, 3000);
  const Rigid3d guess = displaced(truth, {0.83, -0.56, 0.12}, 8.3 * kDeg);  // not on the voxel grid
  BranchAndBoundMatcher3dOptions options;
  options.max_mean_abs_tsdf_m = kThreshold;
  options.linear_search_window_xy_m = 1.0;
  options.linear_search_window_z_m = 0.3;
  options.angular_search_window_deg = 10.0;
  options.refinement.huber_scale_m = 0.1;
  const BranchAndBoundMatcher3d matcher(*map_, options);
  const auto m = matcher.match(points, guess);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(m->accepted) << "score " << m->score << " overlap " << m->overlap_fraction;
  EXPECT_TRUE(m->refined);
  EXPECT_LT((m->T_submap_sensor_discrete.translation() - truth.translation()).norm(), 0.15);
  EXPECT_LT(angle_error(m->T_submap_sensor_discrete, truth), 2.0 * kDeg);
  EXPECT_LT((m->T_submap_sensor.translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(angle_error(m->T_submap_sensor, truth), 1.0 * kDeg);
  // Roll and pitch are the estimate's (the search only turns about the vertical): the submap's
  // vertical seen from the sensor is unchanged.
  const Eigen::Vector3d up_guess = guess.rotation().inverse() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_found = m->T_submap_sensor_discrete.rotation().inverse() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((up_guess - up_found).norm(), 0.0, 1e-9);
  EXPECT_GT(m->angular_step_rad, 0.0);
  EXPECT_LT(m->nodes_visited, 20000U);
}

TEST_F(RoomSubmap3d, RejectsAScanOfADifferentScene) {
  Room corridor;
  corridor.interior = {{-6.0, -1.2, 0.0}, {6.0, 1.2, 2.4}};
  corridor.obstacles = {{{-3.0, -1.2, 0.0}, {-2.6, -0.6, 2.4}}, {{2.0, 0.7, 0.0}, {3.5, 1.2, 0.9}}};
  const auto points = thinned_scan(corridor, Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0), 3000);
  BranchAndBoundMatcher3dOptions options;
  options.max_mean_abs_tsdf_m = kThreshold;
  options.linear_search_window_xy_m = 1.0;
  options.linear_search_window_z_m = 0.3;
  options.angular_search_window_deg = 10.0;
  const BranchAndBoundMatcher3d matcher(*map_, options);
  const Rigid3d seed = Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0);
  const auto m = matcher.match(points, seed);
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(m->accepted);
  // Without the threshold the best leaf is still found, and it is clearly worse than a true match.
  options.prune_with_acceptance_threshold = false;
  const BranchAndBoundMatcher3d unpruned(*map_, options);
  const auto best = unpruned.match(points, seed);
  ASSERT_TRUE(best.ok());
  EXPECT_FALSE(best->accepted);
  EXPECT_GT(best->score, options.max_mean_abs_tsdf_m);
  EXPECT_LT(best->score, std::numeric_limits<double>::infinity());
}

// A loose coarse threshold lets a scan of another scene through; the verification at the final pose
// (interpolated TSDF) rejects it and keeps the true match.
TEST_F(RoomSubmap3d, VerificationRejectsWhatALooseCoarseThresholdLetsThrough) {
  BranchAndBoundMatcher3dOptions options;
  options.max_mean_abs_tsdf_m = 10.0 * kThreshold;
  options.min_overlap_fraction = 0.0;
  options.linear_search_window_xy_m = 1.0;
  options.linear_search_window_z_m = 0.3;
  options.angular_search_window_deg = 10.0;
  options.refinement.huber_scale_m = 0.1;
  const BranchAndBoundMatcher3d loose(*map_, options);
  options.max_verified_rms_m = kVerifiedRms;
  options.min_verified_fraction = 0.5;
  const BranchAndBoundMatcher3d verifying(*map_, options);

  Room corridor;
  corridor.interior = {{-6.0, -1.2, 0.0}, {6.0, 1.2, 2.4}};
  corridor.obstacles = {{{-3.0, -1.2, 0.0}, {-2.6, -0.6, 2.4}}, {{2.0, 0.7, 0.0}, {3.5, 1.2, 0.9}}};
  const Rigid3d seed = Rigid3d::from_translation_rpy({0.0, 0.0, 1.0}, 0.0, 0.0, 0.0);
  const auto other_scene = thinned_scan(corridor, seed, 3000);
  const auto wrong_loose = loose.match(other_scene, seed);
  ASSERT_TRUE(wrong_loose.ok());
  EXPECT_TRUE(wrong_loose->accepted) << "score " << wrong_loose->score;  // the premise of this test
  EXPECT_FALSE(wrong_loose->verified);
  const auto wrong = verifying.match(other_scene, seed);
  ASSERT_TRUE(wrong.ok());
  EXPECT_TRUE(wrong->verified);
  EXPECT_FALSE(wrong->accepted) << "verified RMS " << wrong->verified_rms_m << " fraction " << wrong->verified_fraction;
  EXPECT_GT(wrong->verified_rms_m, kVerifiedRms);

  const Rigid3d truth = Rigid3d::from_translation_rpy({0.6, -0.4, 1.1}, 1.5 * kDeg, -1.0 * kDeg, 0.7);
  const auto points = thinned_scan(room_, truth, 3000);
  const auto right = verifying.match(points, displaced(truth, {0.43, -0.36, 0.12}, 5.3 * kDeg));
  ASSERT_TRUE(right.ok());
  EXPECT_TRUE(right->verified);
  EXPECT_TRUE(right->accepted) << "verified RMS " << right->verified_rms_m << " fraction " << right->verified_fraction;
  EXPECT_LT(right->verified_rms_m, 0.7 * kVerifiedRms);
  EXPECT_GT(right->verified_fraction, 0.8);
  EXPECT_LT((right->T_submap_sensor.translation() - truth.translation()).norm(), 0.05);
}

TEST_F(RoomSubmap3d, ExplicitWindowBoundsTheSearchAndCoarseLevelsWork) {
  const Rigid3d truth = Rigid3d::from_translation_rpy({-1.0, 0.5, 1.0}, 0.0, 0.0, 0.3);
  const auto points = thinned_scan(room_, truth, 2000);
  BranchAndBoundMatcher3dOptions options;
  options.linear_search_window_xy_m = 1.0;
  options.linear_search_window_z_m = 0.3;
  options.angular_search_window_deg = 5.0;
  options.max_mean_abs_tsdf_m = kThreshold;
  options.refine = false;
  const BranchAndBoundMatcher3d matcher(*map_, options);
  const Rigid3d seed = displaced(truth, {0.7, 0.0, 0.0}, 0.0);
  const auto wide = matcher.match(points, seed, 1.0, 0.3, 5.0);
  ASSERT_TRUE(wide.ok());
  EXPECT_TRUE(wide->accepted);
  EXPECT_LT((wide->T_submap_sensor.translation() - truth.translation()).norm(), 0.1);
  // A window that does not reach the truth cannot find it: the best leaf stays inside the window.
  const auto narrow = matcher.match(points, seed, 0.3, 0.1, 2.0);
  ASSERT_TRUE(narrow.ok());
  if (narrow->score < std::numeric_limits<double>::infinity()) {
    const Eigen::Vector3d moved = narrow->T_submap_sensor_discrete.translation() - seed.translation();
    EXPECT_LE(moved.head<2>().lpNorm<Eigen::Infinity>(), 0.3 + 1e-9);
    EXPECT_LE(std::fabs(moved.z()), 0.1 + 1e-9);
  }
  EXPECT_GT((narrow->T_submap_sensor_discrete.translation() - truth.translation()).norm(), 0.3);
  const auto by_options = matcher.match(points, seed);
  ASSERT_TRUE(by_options.ok());
  EXPECT_EQ(by_options->score, wide->score);
  EXPECT_FALSE(matcher.match(points, seed, -1.0, 0.3, 5.0).ok());

  // The coarse level (0.3 m voxels, 0.9 m truncation) finds the same place, less precisely.
  BranchAndBoundMatcher3dOptions coarse_options = options;
  coarse_options.map_level = 1;
  coarse_options.depth = 3;
  coarse_options.max_mean_abs_tsdf_m = 3.0 * kThreshold;  // scales with the voxel size
  const BranchAndBoundMatcher3d coarse(*map_, coarse_options);
  EXPECT_DOUBLE_EQ(coarse.pyramid().resolution_m(), 0.3);
  const auto c = coarse.match(points, seed);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->accepted) << "score " << c->score;
  EXPECT_LT((c->T_submap_sensor_discrete.translation() - truth.translation()).norm(), 0.35);
  EXPECT_LT(coarse.memory_bytes(), matcher.memory_bytes());
}

TEST_F(RoomSubmap3d, ReportsAnErrorForAScanWithoutFinitePoints) {
  const BranchAndBoundMatcher3d matcher(*map_, {});
  const std::vector<Eigen::Vector3d> none;
  EXPECT_FALSE(matcher.match(none, Rigid3d()).ok());
  const std::vector<Eigen::Vector3d> nan{{std::nan(""), 1.0, 0.0}};
  EXPECT_FALSE(matcher.match(nan, Rigid3d()).ok());
  EXPECT_FALSE(matcher.match_exhaustive(nan, Rigid3d()).ok());
}

TEST_F(RoomSubmap3d, RejectsBadOptionsAndEmptyMaps) {
  const MultiResolutionTsdf3d empty({0.1, 2, 3.0, 3.0});
  EXPECT_THROW(BranchAndBoundMatcher3d(empty, {}), std::invalid_argument);
  const auto bad = [](auto change) {
    BranchAndBoundMatcher3dOptions o;
    change(o);
    return o;
  };
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.depth = 0; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.depth = 13; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.map_level = 2; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.map_level = -1; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.max_mean_abs_tsdf_m = 0.0; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.min_overlap_fraction = 1.5; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.max_verified_rms_m = -0.1; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.min_verified_fraction = 1.1; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.linear_search_window_z_m = -0.1; })),
               std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.angular_step_deg = -1.0; })), std::invalid_argument);
  EXPECT_THROW(BranchAndBoundMatcher3d(*map_, bad([](auto& o) { o.refinement.max_iterations = 0; })),
               std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
