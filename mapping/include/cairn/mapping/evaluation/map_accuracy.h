#pragma once
// Map accuracy against the world mesh (ground truth of a simulated course), two complementary numbers:
//
//  * accuracy: for every map point the exact distance to the nearest mesh triangle (how far the map is
//    from the true surfaces; a wrong wall or smeared points raise it). Points farther than
//    max_distance_m are counted as outliers and left out of the statistics (but not out of the
//    within-5/10/20 cm fractions, whose denominator is all map points and which do not depend on
//    max_distance_m).
//  * completeness: the fraction of the mesh surface that the map covers: `surface_samples` points drawn
//    area-uniformly on the mesh (fixed seed, so the number is reproducible) and counted as covered when
//    a map point lies within completeness_radius_m. Parts of the world the robot never saw lower it, so
//    compare completeness between runs of the same course, not across courses.
//
// Pure function of its inputs (single-threaded); throws std::invalid_argument for a mesh without
// triangles or bad options.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cairn/mapping/evaluation/error_statistics.h"
#include "cairn/mapping/evaluation/triangle_mesh.h"

namespace cairn::mapping {

struct MapAccuracyOptions {
  double max_distance_m = std::numeric_limits<double>::infinity();  // farther map points are outliers
  double completeness_radius_m = 0.10;  // a surface sample is covered by a map point this close
  std::size_t surface_samples = 200000;  // area-uniform samples of the mesh for completeness
  std::uint64_t seed = 1;                // of the surface samples
  double grid_cell_size_m = 0.5;         // of the nearest-triangle grid (speed only, never the result)
};

struct MapAccuracy {
  std::size_t map_points = 0;
  std::size_t outliers = 0;              // map points farther than max_distance_m from every triangle
  ErrorStatistics distance_m;            // point-to-mesh distances of the other points
  double fraction_within_5cm = 0.0;      // of all map points
  double fraction_within_10cm = 0.0;
  double fraction_within_20cm = 0.0;
  std::size_t surface_samples = 0;
  double completeness = 0.0;             // fraction of surface samples within completeness_radius_m of the map
  double mesh_area_m2 = 0.0;
};

MapAccuracy evaluate_map_accuracy(std::span<const Eigen::Vector3d> map_points, const TriangleMesh& mesh,
                                  const MapAccuracyOptions& options = {});

// Distance from every point to the nearest triangle (infinity beyond max_distance_m), input order.
std::vector<double> point_to_mesh_distances(std::span<const Eigen::Vector3d> points, const TriangleMesh& mesh,
                                            double max_distance_m = std::numeric_limits<double>::infinity(),
                                            double grid_cell_size_m = 0.5);

// `count` points on the mesh surface, area-uniform (triangle by area, then uniform barycentric), from
// `seed`. Degenerate triangles are never chosen.
std::vector<Eigen::Vector3d> sample_mesh_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

// Fraction of `samples` with a point of `points` within `radius_m` (0 for no samples).
double fraction_covered(std::span<const Eigen::Vector3d> samples, std::span<const Eigen::Vector3d> points,
                        double radius_m);

}  // namespace cairn::mapping
