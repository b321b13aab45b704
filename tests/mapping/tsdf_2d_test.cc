#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_range_inserter_2d.h"

namespace cairn::mapping {
namespace {

constexpr double kPi = std::numbers::pi;

// A scan of `beams` rays over [a0, a1] (sensor frame) whose ranges come from `range_of(angle_in_map)`.
template <typename RangeFn>
LaserScan2d simulate_scan(const Rigid2d& T_map_sensor, double a0, double a1, int beams, RangeFn range_of) {
  LaserScan2d scan;
  scan.angle_min_rad = a0;
  scan.angle_increment_rad = (a1 - a0) / (beams - 1);
  scan.range_max_m = 50.0F;
  for (int i = 0; i < beams; ++i) {
    const double a = T_map_sensor.angle_rad() + scan.angle_rad(static_cast<std::size_t>(i));
    scan.ranges_m.push_back(static_cast<float>(range_of(T_map_sensor.translation(), a)));
  }
  return scan;
}

// Wall x = wall_x seen from the left.
double wall_range(const Eigen::Vector2d& o, double a, double wall_x) {
  const double c = std::cos(a);
  return c > 1e-6 ? (wall_x - o.x()) / c : 100.0;
}

// Inside a circular room of radius R centred at the origin.
double circle_room_range(const Eigen::Vector2d& o, double a, double radius) {
  const Eigen::Vector2d d(std::cos(a), std::sin(a));
  const double b = o.dot(d);
  return -b + std::sqrt(b * b - (o.squaredNorm() - radius * radius));
}

TEST(TsdfGrid2d, RejectsBadOptions) {
  EXPECT_THROW(TsdfGrid2d({0.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(TsdfGrid2d({0.05, -1.0}), std::invalid_argument);
  EXPECT_THROW(TsdfRangeInserter2d({.epsilon_m = -1.0}), std::invalid_argument);
}

TEST(TsdfGrid2d, CellIndexAndCentreHandleNegativeCoordinates) {
  const TsdfGrid2d grid({0.1, 0.3});
  EXPECT_EQ(grid.cell_index({-0.01, 0.05}), Eigen::Vector2i(-1, 0));
  EXPECT_EQ(grid.cell_index({-1.6, 3.25}), Eigen::Vector2i(-16, 32));
  EXPECT_TRUE(grid.cell_center({-1, 0}).isApprox(Eigen::Vector2d(-0.05, 0.05)));
}

TEST(TsdfGrid2d, BilinearInterpolationReproducesALinearFieldAndItsGradient) {
  TsdfGrid2d grid({0.1, 1.0});
  const auto field = [](const Eigen::Vector2d& p) { return 0.2 + 0.5 * p.x() - 0.3 * p.y(); };
  for (int i = -20; i < 20; ++i) {
    for (int j = -20; j < 20; ++j) {
      TsdfCell2d& c = grid.cell({i, j});
      c.sdf_m = static_cast<float>(field(grid.cell_center({i, j})));
      c.weight = 1.0F;
    }
  }
  EXPECT_EQ(grid.block_count(), 16U);  // cells -20..19 fall in blocks -2..1 on each axis: 4 x 4
  EXPECT_EQ(grid.known_cell_count(), 1600U);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-0.733, 1.234), Eigen::Vector2d(0.51, -1.49)}) {
    const auto s = grid.interpolate(p);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(s->sdf_m, field(p), 1e-6);
    EXPECT_NEAR(s->gradient.x(), 0.5, 1e-5);
    EXPECT_NEAR(s->gradient.y(), -0.3, 1e-5);
  }
}

TEST(TsdfGrid2d, InterpolationNeedsAllFourNeighboursKnown) {
  TsdfGrid2d grid({0.1, 1.0});
  const Eigen::Vector2d p(0.1, 0.1);  // between the centres of cells (0,0), (1,0), (0,1), (1,1)
  for (const Eigen::Vector2i& idx : {Eigen::Vector2i(0, 0), Eigen::Vector2i(1, 0), Eigen::Vector2i(0, 1)}) {
    grid.cell(idx) = {0.5F, 1.0F};
  }
  EXPECT_FALSE(grid.interpolate(p).has_value());
  grid.cell({1, 1}) = {0.5F, 0.0F};  // allocated but unknown
  EXPECT_FALSE(grid.interpolate(p).has_value());
  grid.cell({1, 1}).weight = 0.1F;
  ASSERT_TRUE(grid.interpolate(p).has_value());
  EXPECT_NEAR(grid.interpolate(p)->sdf_m, 0.5, 1e-6);
}

TEST(TsdfGrid2d, InterpolationAcrossBlockEdgesMatchesInterpolationInsideABlock) {
  // A linear field over cells that span four blocks: interpolation is exact wherever the four
  // neighbours lie (one block, two, or four), and a block cursor reads the same cells as find().
  TsdfGrid2d grid({0.1, 10.0});
  const auto field = [](const Eigen::Vector2d& p) { return 0.3 * p.x() - 0.2 * p.y() + 0.1; };
  const int e = TsdfGrid2d::kBlockEdgeCells;
  for (int y = -e - 2; y < e + 2; ++y) {
    for (int x = -e - 2; x < e + 2; ++x) grid.cell({x, y}) = {static_cast<float>(field(grid.cell_center({x, y}))), 1.0F};
  }
  TsdfGrid2d::BlockCursor cursor;
  for (int y = -e - 2; y < e + 1; ++y) {
    for (int x = -e - 2; x < e + 1; ++x) {
      const Eigen::Vector2d p = grid.cell_center({x, y}) + Eigen::Vector2d(0.037, 0.061);
      const auto s = grid.interpolate(p);
      ASSERT_TRUE(s.has_value()) << x << " " << y;
      EXPECT_NEAR(s->sdf_m, field(p), 1e-5) << x << " " << y;
      EXPECT_NEAR(s->gradient.x(), 0.3, 1e-4);
      EXPECT_NEAR(s->gradient.y(), -0.2, 1e-4);
      EXPECT_EQ(grid.find({x, y}, cursor), grid.find({x, y}));
    }
  }
  TsdfGrid2d::BlockCursor far;
  EXPECT_EQ(grid.find({10 * e, 10 * e}, far), nullptr);  // block never allocated
  EXPECT_EQ(grid.find({10 * e + 1, 10 * e}, far), nullptr);
  TsdfGrid2d::BlockCursor writer;
  grid.cell({10 * e, 10 * e}, writer).weight = 2.0F;
  EXPECT_EQ(grid.find({10 * e, 10 * e})->weight, 2.0F);
  EXPECT_EQ(&grid.cell({10 * e + 1, 10 * e}, writer), grid.find({10 * e + 1, 10 * e}));
}

TEST(TsdfRangeInserter2d, UpdateWeightFollowsEquation510) {
  const TsdfRangeInserter2dOptions o{.epsilon_m = 0.05, .sigma_per_m2 = 100.0, .free_space_weight = 0.3};
  const double tau = 0.15;
  EXPECT_DOUBLE_EQ(tsdf_update_weight(0.5, tau, o), 0.3);
  EXPECT_DOUBLE_EQ(tsdf_update_weight(0.15, tau, o), 1.0);
  EXPECT_DOUBLE_EQ(tsdf_update_weight(0.0, tau, o), 1.0);
  EXPECT_DOUBLE_EQ(tsdf_update_weight(-0.05, tau, o), 1.0);
  EXPECT_NEAR(tsdf_update_weight(-0.15, tau, o), std::exp(-1.0), 1e-12);
  EXPECT_LT(tsdf_update_weight(-0.10, tau, o), 1.0);
  EXPECT_GT(tsdf_update_weight(-0.10, tau, o), tsdf_update_weight(-0.15, tau, o));
}

class WallScene : public ::testing::Test {
 protected:
  static constexpr double kWallX = 2.0;
  WallScene() : grid_({0.05, 0.15}), inserter_({}) {
    for (double y = -0.5; y <= 0.5001; y += 0.1) {
      const Rigid2d pose({0.0, y}, 0.0);
      const LaserScan2d scan = simulate_scan(pose, -0.5, 0.5, 201, [](const Eigen::Vector2d& o, double a) {
        return wall_range(o, a, kWallX);
      });
      inserter_.insert(scan, pose, grid_);
    }
  }
  TsdfGrid2d grid_;
  TsdfRangeInserter2d inserter_;
};

TEST_F(WallScene, DistanceNearAWallIsTheSignedDistanceToIt) {
  for (double x = 1.88; x <= 2.12; x += 0.01) {
    const auto s = grid_.interpolate({x, 0.013});
    ASSERT_TRUE(s.has_value()) << "x = " << x;
    EXPECT_NEAR(s->sdf_m, kWallX - x, 0.01) << "x = " << x;
    EXPECT_NEAR(s->gradient.x(), -1.0, 0.1) << "x = " << x;
  }
}

TEST_F(WallScene, ZeroCrossingLiesOnTheWall) {
  // Bisection along y = 0.3 for the surface.
  double lo = 1.8;
  double hi = 2.12;
  ASSERT_GT(grid_.interpolate({lo, 0.3})->sdf_m, 0.0);
  ASSERT_LT(grid_.interpolate({hi, 0.3})->sdf_m, 0.0);
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (grid_.interpolate({mid, 0.3})->sdf_m > 0.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, kWallX, 0.01);
}

TEST_F(WallScene, FreeSpaceIsTruncatedAndBehindTheBandIsUnknown) {
  const auto free_space = grid_.interpolate({1.0, 0.0});
  ASSERT_TRUE(free_space.has_value());
  EXPECT_NEAR(free_space->sdf_m, 0.15, 1e-6);
  // Only free-space updates reached this cell: its weight is a whole number of w_free, at least one
  // per scan (11 scans), and ~10 rays of each scan cross a 5 cm cell 1 m away.
  const double rays = grid_.find(grid_.cell_index({1.0, 0.0}))->weight / 0.3;
  EXPECT_NEAR(rays, std::round(rays), 1e-3);
  EXPECT_GE(rays, 11.0 * 5);
  EXPECT_LE(rays, 11.0 * 20);
  EXPECT_FALSE(grid_.interpolate({2.3, 0.0}).has_value());
  EXPECT_FALSE(grid_.interpolate({-0.2, 0.0}).has_value());  // behind the sensors: never observed
}

TEST_F(WallScene, InsertingTheSameScanAgainKeepsValuesAndAddsWeight) {
  const Eigen::Vector2i idx = grid_.cell_index({1.97, 0.02});
  const TsdfCell2d before = *grid_.find(idx);
  const Rigid2d pose({0.0, 0.0}, 0.0);
  TsdfGrid2d single({0.05, 0.15});
  const LaserScan2d scan = simulate_scan(pose, -0.5, 0.5, 201, [](const Eigen::Vector2d& o, double a) {
    return wall_range(o, a, kWallX);
  });
  inserter_.insert(scan, pose, single);
  const TsdfCell2d once = *single.find(idx);
  inserter_.insert(scan, pose, single);
  const TsdfCell2d twice = *single.find(idx);
  EXPECT_NEAR(twice.sdf_m, once.sdf_m, 1e-6);
  EXPECT_NEAR(twice.weight, 2.0F * once.weight, 1e-4);
  EXPECT_GT(before.weight, once.weight);
}

TEST(TsdfRangeInserter2d, CircularRoomSeenFromInsideGivesRadialDistance) {
  constexpr double kRadius = 3.0;
  TsdfGrid2d grid({0.05, 0.2});
  const TsdfRangeInserter2d inserter({});
  for (const Eigen::Vector2d& o : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.2, -0.1), Eigen::Vector2d(-0.15, 0.2)}) {
    const Rigid2d pose(o, 0.3);
    const LaserScan2d scan = simulate_scan(pose, -kPi, kPi - 2 * kPi / 720, 720, [](const Eigen::Vector2d& p, double a) {
      return circle_room_range(p, a, kRadius);
    });
    inserter.insert(scan, pose, grid);
  }
  int checked = 0;
  for (int k = 0; k < 36; ++k) {
    const double a = 2 * kPi * k / 36.0 + 0.01;
    for (double r = kRadius - 0.12; r <= kRadius + 0.12; r += 0.03) {
      const Eigen::Vector2d p = r * Eigen::Vector2d(std::cos(a), std::sin(a));
      const auto s = grid.interpolate(p);
      ASSERT_TRUE(s.has_value()) << "a = " << a << " r = " << r;
      EXPECT_NEAR(s->sdf_m, kRadius - r, 0.015) << "a = " << a << " r = " << r;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 36 * 9);
}

TEST(TsdfRangeInserter2d, SkipsInvalidBeamsAndLimitsFreeSpaceCarving) {
  TsdfGrid2d grid({0.05, 0.15});
  const TsdfRangeInserter2d inserter({.max_free_space_m = 0.5});
  LaserScan2d scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 0.1;
  scan.range_max_m = 10.0F;
  scan.ranges_m = {3.0F, 10.0F, NAN};
  inserter.insert(scan, Rigid2d::identity(), grid);
  EXPECT_NE(grid.find(grid.cell_index({2.9, 0.01})), nullptr);
  const TsdfCell2d* near_sensor = grid.find(grid.cell_index({1.0, 0.01}));
  EXPECT_TRUE(near_sensor == nullptr || near_sensor->weight == 0.0F);
  // The max-range beam (angle 0.1) carved nothing.
  const Eigen::Vector2d on_second = 5.0 * Eigen::Vector2d(std::cos(0.1), std::sin(0.1));
  const TsdfCell2d* c = grid.find(grid.cell_index(on_second));
  EXPECT_TRUE(c == nullptr || c->weight == 0.0F);
}

}  // namespace
}  // namespace cairn::mapping
