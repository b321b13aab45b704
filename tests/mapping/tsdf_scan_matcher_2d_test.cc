#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_range_inserter_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_scan_matcher_2d.h"

namespace cairn::mapping {
namespace {

constexpr double kPi = std::numbers::pi;

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// An 8 m x 5 m room with a box and an L-shaped wall piece inside, so every direction is constrained.
std::vector<Segment> room() {
  std::vector<Segment> s;
  const auto box = [&s](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(-4.0, -2.5, 4.0, 2.5);
  box(1.0, -0.6, 1.6, 0.2);
  s.push_back({{-2.5, 1.2}, {-1.0, 1.2}});
  s.push_back({{-2.5, 1.2}, {-2.5, 0.4}});
  return s;
}

double cast(const std::vector<Segment>& world, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& seg : world) {
    const Eigen::Vector2d e = seg.b - seg.a;
    const double den = d.x() * (-e.y()) - d.y() * (-e.x());
    if (std::fabs(den) < 1e-12) continue;
    const Eigen::Vector2d w = seg.a - o;
    const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
    const double u = (d.x() * w.y() - d.y() * w.x()) / den;
    if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

std::vector<Eigen::Vector2d> scan_points(const std::vector<Segment>& world, const Rigid2d& T_map_sensor, int beams) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < beams; ++i) {
    const double a = -kPi + 2 * kPi * i / beams;
    const Eigen::Vector2d dir_sensor(std::cos(a), std::sin(a));
    const Eigen::Vector2d dir_map = T_map_sensor.rotation_matrix() * dir_sensor;
    const double r = cast(world, T_map_sensor.translation(), dir_map);
    if (std::isfinite(r) && r < 30.0) points.push_back(r * dir_sensor);
  }
  return points;
}

class RoomMatching : public ::testing::Test {
 protected:
  RoomMatching() : grid_({0.05, 0.3}) {
    const TsdfRangeInserter2d inserter({});
    for (const Rigid2d& pose : {Rigid2d({0.0, 0.0}, 0.0), Rigid2d({-1.5, -1.0}, 0.7), Rigid2d({2.5, 1.0}, -1.2),
                                Rigid2d({-3.0, 1.8}, 2.0), Rigid2d({2.8, -1.7}, 3.0)}) {
      const auto pts = scan_points(world_, pose, 720);
      inserter.insert_points(pts, pose, grid_);
    }
  }
  std::vector<Segment> world_ = room();
  TsdfGrid2d grid_;
};

TEST_F(RoomMatching, RecoversAKnownOffsetFromAScanAtANewPose) {
  const Rigid2d truth({0.6, -0.4}, 0.35);
  const auto points = scan_points(world_, truth, 360);
  const TsdfScanMatcher2d matcher({});
  for (const Rigid2d& offset : {Rigid2d({0.12, -0.08}, 3.0 * kPi / 180), Rigid2d({-0.1, 0.1}, -2.0 * kPi / 180),
                                Rigid2d({0.0, 0.15}, 0.0)}) {
    const Rigid2d seed = truth * offset;
    const auto result = matcher.match(grid_, points, seed);
    ASSERT_TRUE(result.ok()) << result.error().message;
    const Rigid2d error = truth.inverse() * result->T_map_sensor;
    EXPECT_LT(error.translation().norm(), 0.01) << "seed offset " << offset.translation().transpose();
    EXPECT_LT(std::fabs(error.angle_rad()), 0.2 * kPi / 180);
    EXPECT_LT(result->final_cost, result->initial_cost);
  }
}

TEST_F(RoomMatching, StaysAtTheTruthWhenSeededThere) {
  const Rigid2d truth({-0.8, 0.5}, -0.6);
  const auto points = scan_points(world_, truth, 360);
  const auto result = TsdfScanMatcher2d({}).match(grid_, points, truth);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const Rigid2d error = truth.inverse() * result->T_map_sensor;
  EXPECT_LT(error.translation().norm(), 0.005);
  EXPECT_LT(std::fabs(error.angle_rad()), 0.1 * kPi / 180);
}

TEST_F(RoomMatching, RefusesASeedOutsideTheMap) {
  const auto points = scan_points(world_, Rigid2d({0.5, 0.0}, 0.0), 360);
  const auto result = TsdfScanMatcher2d({}).match(grid_, points, Rigid2d({50.0, 50.0}, 0.0));
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("known map cells"), std::string::npos);
  EXPECT_FALSE(TsdfScanMatcher2d({}).match(grid_, {}, Rigid2d::identity()).ok());
  EXPECT_THROW(TsdfScanMatcher2d({.max_iterations = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
