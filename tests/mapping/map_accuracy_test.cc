#include "cairn/mapping/evaluation/map_accuracy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/evaluation/nearest_triangle_grid.h"
#include "cairn/mapping/evaluation/point_triangle_distance.h"

namespace cairn::mapping {
namespace {

using Eigen::Vector3d;

void add_quad(TriangleMesh& mesh, const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {a, b, c, d});
  mesh.triangles.push_back({first, first + 1, first + 2});
  mesh.triangles.push_back({first, first + 2, first + 3});
}

// Closed axis-aligned box, two triangles per face.
TriangleMesh box_mesh(const Vector3d& lo, const Vector3d& hi) {
  TriangleMesh mesh;
  const auto corner = [&](int x, int y, int z) { return Vector3d(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
  add_quad(mesh, corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(0, 1, 0));  // bottom
  add_quad(mesh, corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1));  // top
  add_quad(mesh, corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(0, 0, 1));  // y = lo
  add_quad(mesh, corner(0, 1, 0), corner(1, 1, 0), corner(1, 1, 1), corner(0, 1, 1));  // y = hi
  add_quad(mesh, corner(0, 0, 0), corner(0, 1, 0), corner(0, 1, 1), corner(0, 0, 1));  // x = lo
  add_quad(mesh, corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, 0, 1));  // x = hi
  return mesh;
}

double brute_force_distance(const Vector3d& p, const TriangleMesh& mesh) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    best = std::min(best, point_triangle_distance(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]));
  }
  return best;
}

TEST(MapAccuracy, BoxPointsOffsetByKnownDistancesGiveTheirStatistics) {
  // Box 4 x 2 x 1 m; points over the middle of the top face (nearest surface: the top face) raised by
  // known offsets, and points inside just below the top face (distance = depth).
  const TriangleMesh box = box_mesh({0, 0, 0}, {4, 2, 1});
  const std::vector<double> offsets = {0.0, 0.01, 0.03, 0.045, 0.07, 0.12, 0.15, 0.19, 0.3, 0.6};
  std::vector<Vector3d> points;
  std::vector<double> expected;
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> x(1.0, 3.0);
  std::uniform_real_distribution<double> y(0.7, 1.3);
  for (int round = 0; round < 20; ++round) {
    for (const double d : offsets) {
      points.emplace_back(x(random), y(random), 1.0 + d);
      expected.push_back(d);
    }
    points.emplace_back(x(random), y(random), 1.0 - 0.04);  // inside: 4 cm below the top
    expected.push_back(0.04);
  }
  MapAccuracyOptions options;
  options.surface_samples = 1000;
  const MapAccuracy m = evaluate_map_accuracy(points, box, options);
  const ErrorStatistics want = summarize_errors(expected);
  EXPECT_EQ(m.map_points, points.size());
  EXPECT_EQ(m.outliers, 0U);
  EXPECT_EQ(m.distance_m.count, want.count);
  EXPECT_NEAR(m.distance_m.mean, want.mean, 1e-9);
  EXPECT_NEAR(m.distance_m.median, want.median, 1e-9);
  EXPECT_NEAR(m.distance_m.p95, want.p95, 1e-9);
  EXPECT_NEAR(m.distance_m.max, 0.6, 1e-9);
  EXPECT_NEAR(m.distance_m.rmse, want.rmse, 1e-9);
  // Per round of 11: within 5 cm {0, 0.01, 0.03, 0.045, inside 0.04} = 5, 10 cm +0.07 = 6, 20 cm +0.12 0.15 0.19 = 9.
  EXPECT_NEAR(m.fraction_within_5cm, 5.0 / 11.0, 1e-12);
  EXPECT_NEAR(m.fraction_within_10cm, 6.0 / 11.0, 1e-12);
  EXPECT_NEAR(m.fraction_within_20cm, 9.0 / 11.0, 1e-12);
  EXPECT_NEAR(m.mesh_area_m2, 2 * (4 * 2 + 4 * 1 + 2 * 1), 1e-9);

  // With a 0.25 m cap the 0.3 and 0.6 m points become outliers, left out of the statistics only.
  options.max_distance_m = 0.25;
  const MapAccuracy capped = evaluate_map_accuracy(points, box, options);
  EXPECT_EQ(capped.outliers, 40U);
  EXPECT_EQ(capped.distance_m.count, points.size() - 40);
  EXPECT_NEAR(capped.distance_m.max, 0.19, 1e-9);
  EXPECT_NEAR(capped.fraction_within_20cm, m.fraction_within_20cm, 1e-12);
  // A cap below 20 cm leaves the fractions alone too.
  options.max_distance_m = 0.02;
  const MapAccuracy tight = evaluate_map_accuracy(points, box, options);
  EXPECT_EQ(tight.outliers, points.size() - 40);  // only the 0 and 0.01 m points are within 2 cm
  EXPECT_NEAR(tight.fraction_within_10cm, m.fraction_within_10cm, 1e-12);
  EXPECT_NEAR(tight.fraction_within_20cm, m.fraction_within_20cm, 1e-12);
}

TEST(MapAccuracy, GridDistancesEqualABruteForceScan) {
  TriangleMesh mesh = box_mesh({0, 0, 0}, {4, 2, 1});
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> coordinate(-1.0, 6.0);
  // Plus small slanted triangles scattered around, and one long thin one across the grid.
  for (int i = 0; i < 60; ++i) {
    const Vector3d a(coordinate(random), coordinate(random), coordinate(random) * 0.3);
    const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), {a, a + Vector3d(0.3, 0.1, 0.2), a + Vector3d(-0.1, 0.25, 0.05)});
    mesh.triangles.push_back({first, first + 1, first + 2});
  }
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {Vector3d(-1, -1, 2), Vector3d(6, 5, 2.2), Vector3d(6, 5.05, 2.1)});
  mesh.triangles.push_back({first, first + 1, first + 2});

  std::vector<Vector3d> points;
  std::uniform_real_distribution<double> wide(-8.0, 12.0);  // many points outside the grid's bounds
  for (int i = 0; i < 2000; ++i) points.emplace_back(wide(random), wide(random), wide(random) * 0.5);
  for (const double cell : {0.1, 0.5, 3.0}) {
    const std::vector<double> grid = point_to_mesh_distances(points, mesh, std::numeric_limits<double>::infinity(), cell);
    ASSERT_EQ(grid.size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      ASSERT_DOUBLE_EQ(grid[i], brute_force_distance(points[i], mesh)) << "cell " << cell << " point " << i;
    }
  }
  // A cap answers infinity exactly for the points beyond it.
  const std::vector<double> capped = point_to_mesh_distances(points, mesh, 0.5, 0.25);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double d = brute_force_distance(points[i], mesh);
    if (d <= 0.5) {
      ASSERT_DOUBLE_EQ(capped[i], d) << i;
    } else {
      ASSERT_TRUE(std::isinf(capped[i])) << i;
    }
  }
}

TEST(MapAccuracy, SurfaceSamplesLieOnTheMeshUniformlyByArea) {
  // Two squares of 1 m^2 and 3 m^2: about a quarter of the samples on the first.
  TriangleMesh mesh;
  add_quad(mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  add_quad(mesh, {5, 0, 0}, {8, 0, 0}, {8, 1, 0}, {5, 1, 0});
  const std::vector<Vector3d> samples = sample_mesh_surface(mesh, 40000, 5);
  ASSERT_EQ(samples.size(), 40000U);
  std::size_t on_first = 0;
  for (const Vector3d& s : samples) {
    EXPECT_NEAR(brute_force_distance(s, mesh), 0.0, 1e-12);
    if (s.x() < 2.0) ++on_first;
  }
  EXPECT_NEAR(static_cast<double>(on_first) / samples.size(), 0.25, 0.01);
  EXPECT_EQ(sample_mesh_surface(mesh, 10, 5), sample_mesh_surface(mesh, 10, 5));  // fixed seed, same samples
}

TEST(MapAccuracy, CompletenessOfAHalfCoveredMeshIsAboutOneHalf) {
  // Two equal squares 2 m apart; the map covers the first one with a 2 cm lattice and nothing else.
  TriangleMesh mesh;
  add_quad(mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  add_quad(mesh, {3, 0, 0}, {4, 0, 0}, {4, 1, 0}, {3, 1, 0});
  std::vector<Vector3d> map;
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) map.emplace_back(i * 0.02, j * 0.02, 0.01);
  }
  MapAccuracyOptions options;
  options.surface_samples = 20000;
  const MapAccuracy m = evaluate_map_accuracy(map, mesh, options);
  EXPECT_EQ(m.surface_samples, 20000U);
  EXPECT_NEAR(m.completeness, 0.5, 0.015);
  EXPECT_NEAR(m.distance_m.max, 0.01, 1e-9);

  // Lifted 15 cm the lattice is farther than the 10 cm radius from every sample.
  for (Vector3d& p : map) p.z() = 0.15;
  EXPECT_EQ(evaluate_map_accuracy(map, mesh, options).completeness, 0.0);
  EXPECT_EQ(evaluate_map_accuracy(std::vector<Vector3d>{}, mesh, options).completeness, 0.0);
}

TEST(MapAccuracy, RejectsAMeshWithoutTriangles) {
  EXPECT_THROW(evaluate_map_accuracy(std::vector<Vector3d>{{0, 0, 0}}, TriangleMesh{}), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
