#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/slam2d/submap_2d.h"

namespace cairn::mapping {
namespace {

// End points of a wall at x = 2 m seen from the sensor origin, beams -45..45 deg.
std::vector<Eigen::Vector2d> wall_points() {
  std::vector<Eigen::Vector2d> points;
  for (int deg = -45; deg <= 45; ++deg) {
    const double a = deg * std::numbers::pi / 180.0;
    points.emplace_back(2.0, 2.0 * std::tan(a));
  }
  return points;
}

TEST(Submap2d, BothResolutionsKeepTheSameRelativeTruncation) {
  Submap2dOptions o;
  o.fine_resolution_m = 0.05;
  o.coarse_resolution_m = 0.1;
  o.truncation_cells = 3.0;
  const Submap2d s(Rigid2d::identity(), o);
  EXPECT_NEAR(s.fine().truncation_distance_m() / s.fine().resolution_m(), 3.0, 1e-12);
  EXPECT_NEAR(s.coarse().truncation_distance_m() / s.coarse().resolution_m(), 3.0, 1e-12);
  EXPECT_NEAR(s.coarse().truncation_distance_m(), 0.3, 1e-12);
}

TEST(Submap2d, FinishesAfterTheConfiguredInsertionsAndIgnoresMore) {
  Submap2dOptions o;
  o.insertions_per_submap = 3;
  Submap2d s(Rigid2d::identity(), o);
  const std::vector<Eigen::Vector2d> points = wall_points();
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(s.finished());
    EXPECT_TRUE(s.insert(points, Rigid2d::identity()));
  }
  EXPECT_TRUE(s.finished());
  const std::size_t known = s.fine().known_cell_count();
  EXPECT_FALSE(s.insert(points, Rigid2d({0.5, 0.0}, 0.0)));
  EXPECT_EQ(s.fine().known_cell_count(), known);
  EXPECT_EQ(s.insertion_count(), 3U);
}

TEST(Submap2d, GridsLiveInTheSubmapFrame) {
  // A submap whose origin is at (10, 5) rotated 90 deg: a wall 2 m ahead of a sensor at the submap
  // origin lies at x = 2 in submap coordinates, whatever the global pose.
  const Rigid2d T_local_submap({10.0, 5.0}, std::numbers::pi / 2);
  Submap2d s(T_local_submap, Submap2dOptions{});
  s.insert(wall_points(), T_local_submap);
  const auto on_wall = s.fine().interpolate({2.0, 0.0});
  ASSERT_TRUE(on_wall.has_value());
  EXPECT_NEAR(on_wall->sdf_m, 0.0, 0.03);
  const auto in_front = s.fine().interpolate({1.9, 0.0});
  ASSERT_TRUE(in_front.has_value());
  EXPECT_GT(in_front->sdf_m, 0.05);
  EXPECT_FALSE(s.fine().interpolate({12.0, 7.0}).has_value());
  // The tracked bounds hold the wall cells.
  EXPECT_TRUE(s.fine_cell_bounds().contains(s.fine().cell_index({2.0, 0.0})));
  EXPECT_TRUE(s.coarse_cell_bounds().contains(s.coarse().cell_index({2.0, 1.9})));
}

TEST(Submap2d, RejectsNonsenseOptions) {
  Submap2dOptions o;
  o.insertions_per_submap = 0;
  EXPECT_THROW(Submap2d(Rigid2d::identity(), o), std::invalid_argument);
  o = Submap2dOptions{};
  o.coarse_resolution_m = 0.0;
  EXPECT_THROW(Submap2d(Rigid2d::identity(), o), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
