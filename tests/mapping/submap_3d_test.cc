#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/slam3d/active_submaps_3d.h"
#include "cairn/mapping/slam3d/submap_3d.h"

namespace cairn::mapping {
namespace {

Submap3dOptions small_options(std::size_t insertions) {
  Submap3dOptions options;
  options.map.finest_resolution_m = 0.1;
  options.map.levels = 2;
  options.insertions_per_submap = insertions;
  return options;
}

// A patch of wall at x = 2 in the sensor frame.
std::vector<Eigen::Vector3d> wall_points() {
  std::vector<Eigen::Vector3d> points;
  for (double y = -0.5; y <= 0.5; y += 0.05) {
    for (double z = -0.5; z <= 0.5; z += 0.05) points.emplace_back(2.0, y, z);
  }
  return points;
}

TEST(Submap3d, StoresTheSweepInItsOwnFrameSoItCanMoveWithoutReinsertion) {
  const Rigid3d T_local_submap = Rigid3d::from_translation_rpy({10.0, -4.0, 1.0}, 0.0, 0.0, 1.2);
  Submap3d submap(T_local_submap, small_options(2));
  // The sensor sits at the submap origin; points given in the local frame.
  std::vector<Eigen::Vector3d> ends;
  for (const Eigen::Vector3d& p : wall_points()) ends.push_back(T_local_submap * p);
  const Eigen::Vector3d origin = T_local_submap.translation();
  EXPECT_TRUE(submap.insert(ends, {&origin, 1}, {}));
  // In the submap frame the wall is at x = 2.
  const auto at_wall = submap.map().interpolate({2.0, 0.0, 0.0});
  ASSERT_TRUE(at_wall.has_value());
  EXPECT_NEAR(at_wall->sample.sdf_m, 0.0, 0.03);
  EXPECT_FALSE(submap.map().interpolate(ends.front()).has_value());  // nothing at the local-frame coordinates
  EXPECT_FALSE(submap.finished());
  EXPECT_TRUE(submap.insert(ends, {&origin, 1}, {}));
  EXPECT_TRUE(submap.finished());
  EXPECT_FALSE(submap.insert(ends, {&origin, 1}, {}));  // immutable once finished
  EXPECT_EQ(submap.insertion_count(), 2u);
}

TEST(ActiveSubmaps3d, KeepsTwoHalfOverlappingSubmapsAndHandsOutEachWhenFinished) {
  ActiveSubmaps3d submaps(small_options(4));
  const std::vector<Eigen::Vector3d> ends = wall_points();
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<std::size_t> finished_at;
  std::vector<std::size_t> active_counts;
  for (std::size_t sweep = 0; sweep < 12; ++sweep) {
    const InsertionResult3d r = submaps.insert(ends, {&origin, 1}, {}, Rigid3d::identity());
    for (const auto& f : r.finished) {
      EXPECT_TRUE(f->finished());
      finished_at.push_back(sweep);
    }
    active_counts.push_back(r.inserted_into.size());
  }
  // First submap alone for 2 sweeps, then two at a time; one finishes every 2 sweeps from sweep 3 on.
  EXPECT_EQ(active_counts, (std::vector<std::size_t>{1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2}));
  EXPECT_EQ(finished_at, (std::vector<std::size_t>{3, 5, 7, 9, 11}));
  ASSERT_NE(submaps.matching_submap(), nullptr);
  EXPECT_EQ(submaps.matching_submap()->insertion_count(), 2u);  // the older of the two active ones
  EXPECT_THROW(ActiveSubmaps3d(small_options(0)), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
