#include "cairn/mapping/evaluation/map_accuracy.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "cairn/mapping/evaluation/nearest_triangle_grid.h"
#include "cairn/mapping/voxel_hash_index.h"
#include "cairn/mapping/voxel_key.h"

namespace cairn::mapping {
namespace {

constexpr double kLargestFractionRadiusM = 0.20;

VoxelKey key_of(const Eigen::Vector3d& p, double inverse_cell) {
  return {static_cast<std::int32_t>(std::floor(p.x() * inverse_cell)),
          static_cast<std::int32_t>(std::floor(p.y() * inverse_cell)),
          static_cast<std::int32_t>(std::floor(p.z() * inverse_cell))};
}

}  // namespace

std::vector<double> point_to_mesh_distances(std::span<const Eigen::Vector3d> points, const TriangleMesh& mesh,
                                            double max_distance_m, double grid_cell_size_m) {
  NearestTriangleGridOptions grid_options;
  grid_options.cell_size_m = grid_cell_size_m;
  const NearestTriangleGrid grid(mesh, grid_options);
  NearestTriangleGrid::Query query(grid);
  std::vector<double> distances;
  distances.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const std::optional<NearestTriangle> nearest = grid.nearest(p, query, max_distance_m);
    distances.push_back(nearest ? nearest->distance_m : std::numeric_limits<double>::infinity());
  }
  return distances;
}

std::vector<Eigen::Vector3d> sample_mesh_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  std::vector<double> cumulative_area;
  cumulative_area.reserve(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    total += triangle_area(mesh, i);
    cumulative_area.push_back(total);
  }
  if (!(total > 0.0)) throw std::invalid_argument("sample_mesh_surface: the mesh has no area");
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    // upper_bound skips zero-area triangles (their cumulative value repeats the previous one).
    const auto it = std::upper_bound(cumulative_area.begin(), cumulative_area.end(), uniform(random) * total);
    const std::size_t index = std::min<std::size_t>(it - cumulative_area.begin(), cumulative_area.size() - 1);
    const auto& t = mesh.triangles[index];
    // Uniform on a triangle: a = 1 - sqrt(u), b = sqrt(u) (1 - v), c = sqrt(u) v (Osada et al. 2002, eq. 1).
    const double su = std::sqrt(uniform(random));
    const double v = uniform(random);
    samples.push_back((1.0 - su) * mesh.vertices[t[0]] + su * (1.0 - v) * mesh.vertices[t[1]] +
                      su * v * mesh.vertices[t[2]]);
  }
  return samples;
}

double fraction_covered(std::span<const Eigen::Vector3d> samples, std::span<const Eigen::Vector3d> points,
                        double radius_m) {
  if (samples.empty()) return 0.0;
  if (!(radius_m > 0.0)) throw std::invalid_argument("fraction_covered: radius must be positive");
  // Points bucketed in cells of edge radius_m (compressed lists): a point within radius_m of a sample
  // lies in the sample's cell or one of its 26 neighbours.
  const double inverse_cell = 1.0 / radius_m;
  VoxelHashIndex<> index;
  std::vector<std::uint32_t> bucket_of_point(points.size());
  std::vector<std::uint32_t> bucket_size;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [bucket, inserted] =
        index.find_or_insert(key_of(points[i], inverse_cell), static_cast<std::uint32_t>(bucket_size.size()));
    if (inserted) bucket_size.push_back(0);
    ++bucket_size[bucket];
    bucket_of_point[i] = bucket;
  }
  std::vector<std::uint32_t> bucket_begin(bucket_size.size() + 1, 0);
  for (std::size_t b = 0; b < bucket_size.size(); ++b) bucket_begin[b + 1] = bucket_begin[b] + bucket_size[b];
  std::vector<std::uint32_t> fill(bucket_begin.begin(), bucket_begin.end() - 1);
  std::vector<std::uint32_t> points_by_bucket(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) points_by_bucket[fill[bucket_of_point[i]]++] = static_cast<std::uint32_t>(i);

  const double radius_sq = radius_m * radius_m;
  std::size_t covered = 0;
  for (const Eigen::Vector3d& s : samples) {
    const VoxelKey centre = key_of(s, inverse_cell);
    bool found = false;
    for (int dz = -1; dz <= 1 && !found; ++dz) {
      for (int dy = -1; dy <= 1 && !found; ++dy) {
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          const std::uint32_t bucket = index.find({centre.x + dx, centre.y + dy, centre.z + dz});
          if (bucket == VoxelHashIndex<>::kNotFound) continue;
          for (std::uint32_t k = bucket_begin[bucket]; k < bucket_begin[bucket + 1] && !found; ++k) {
            found = (points[points_by_bucket[k]] - s).squaredNorm() <= radius_sq;
          }
        }
      }
    }
    if (found) ++covered;
  }
  return static_cast<double>(covered) / static_cast<double>(samples.size());
}

MapAccuracy evaluate_map_accuracy(std::span<const Eigen::Vector3d> map_points, const TriangleMesh& mesh,
                                  const MapAccuracyOptions& options) {
  if (!(options.max_distance_m > 0.0)) throw std::invalid_argument("map accuracy: max distance must be positive");
  MapAccuracy out;
  out.map_points = map_points.size();
  // Searched at least 20 cm far so that the within-5/10/20 cm fractions never depend on the outlier cap.
  const std::vector<double> distances = point_to_mesh_distances(
      map_points, mesh, std::max(options.max_distance_m, kLargestFractionRadiusM), options.grid_cell_size_m);
  std::vector<double> inliers;
  inliers.reserve(distances.size());
  std::size_t within_5 = 0;
  std::size_t within_10 = 0;
  std::size_t within_20 = 0;
  for (const double d : distances) {
    if (d <= options.max_distance_m) {
      inliers.push_back(d);
    } else {
      ++out.outliers;
    }
    within_5 += d <= 0.05 ? 1 : 0;
    within_10 += d <= 0.10 ? 1 : 0;
    within_20 += d <= kLargestFractionRadiusM ? 1 : 0;
  }
  out.distance_m = summarize_errors(inliers);
  if (!distances.empty()) {
    const double n = static_cast<double>(distances.size());
    out.fraction_within_5cm = static_cast<double>(within_5) / n;
    out.fraction_within_10cm = static_cast<double>(within_10) / n;
    out.fraction_within_20cm = static_cast<double>(within_20) / n;
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) out.mesh_area_m2 += triangle_area(mesh, i);
  const std::vector<Eigen::Vector3d> samples = sample_mesh_surface(mesh, options.surface_samples, options.seed);
  out.surface_samples = samples.size();
  out.completeness = fraction_covered(samples, map_points, options.completeness_radius_m);
  return out;
}

}  // namespace cairn::mapping
