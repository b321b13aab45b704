#include "cairn/mapping/evaluation/point_triangle_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace cairn::mapping {
namespace {

using Eigen::Vector3d;

// Right triangle in z = 0 with legs of 2 m on the x and y axes.
const Vector3d kA(0, 0, 0);
const Vector3d kB(2, 0, 0);
const Vector3d kC(0, 2, 0);

void expect_closest(const Vector3d& p, const Vector3d& expected_point, double expected_distance) {
  const Vector3d q = closest_point_on_triangle(p, kA, kB, kC);
  EXPECT_NEAR((q - expected_point).norm(), 0.0, 1e-12) << "p = " << p.transpose() << ", got " << q.transpose();
  EXPECT_NEAR(point_triangle_distance(p, kA, kB, kC), expected_distance, 1e-12) << "p = " << p.transpose();
}

TEST(PointTriangleDistance, AboveTheFaceIsTheHeightOverTheProjection) {
  expect_closest({0.5, 0.5, 3.0}, {0.5, 0.5, 0.0}, 3.0);
  expect_closest({0.5, 1.0, -0.25}, {0.5, 1.0, 0.0}, 0.25);
}

TEST(PointTriangleDistance, VertexRegionsGiveTheVertex) {
  expect_closest({-1.0, -1.0, 0.0}, kA, std::sqrt(2.0));
  expect_closest({3.0, -1.0, 1.0}, kB, std::sqrt(3.0));
  expect_closest({-1.0, 3.0, 0.0}, kC, std::sqrt(2.0));
}

TEST(PointTriangleDistance, EdgeRegionsGiveTheFootOnTheEdge) {
  expect_closest({1.0, -2.0, 0.0}, {1.0, 0.0, 0.0}, 2.0);          // edge ab
  expect_closest({-3.0, 1.0, 4.0}, {0.0, 1.0, 0.0}, 5.0);          // edge ac
  expect_closest({2.0, 2.0, 0.0}, {1.0, 1.0, 0.0}, std::sqrt(2.0));  // hypotenuse bc
  expect_closest({2.0, 2.0, 1.0}, {1.0, 1.0, 0.0}, std::sqrt(3.0));
}

TEST(PointTriangleDistance, DegenerateTrianglesUseTheirEdges) {
  const Vector3d p(1.0, 1.0, 0.0);
  EXPECT_NEAR(point_triangle_distance(p, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}), 1.0, 1e-12);  // collinear
  EXPECT_NEAR(point_triangle_distance({1, 1, 3}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}), 2.0, 1e-12);  // one point
  EXPECT_NEAR(point_triangle_distance({5, 0, 0}, {0, 0, 0}, {0, 0, 0}, {3, 0, 0}), 2.0, 1e-12);  // a == b
}

// Slow obvious reference: the nearest of a dense barycentric lattice on the triangle. The exact
// distance can never exceed it, and is below it by at most the lattice spacing.
TEST(PointTriangleDistance, MatchesADenseSampleOfRandomTriangles) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  const auto random_point = [&] { return Vector3d(coordinate(random), coordinate(random), coordinate(random)); };
  constexpr int kSteps = 200;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3d a = random_point();
    const Vector3d b = random_point();
    const Vector3d c = random_point();
    const Vector3d p = random_point() * 2.0;
    double sampled = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; i + j <= kSteps; ++j) {
        const double u = static_cast<double>(i) / kSteps;
        const double v = static_cast<double>(j) / kSteps;
        sampled = std::min(sampled, (a + u * (b - a) + v * (c - a) - p).norm());
      }
    }
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / kSteps;
    const double exact = point_triangle_distance(p, a, b, c);
    EXPECT_LE(exact, sampled + 1e-12) << "trial " << trial;
    EXPECT_GE(exact, sampled - spacing) << "trial " << trial;
  }
}

}  // namespace
}  // namespace cairn::mapping
