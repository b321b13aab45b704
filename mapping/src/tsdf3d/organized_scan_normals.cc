#include "cairn/mapping/tsdf3d/organized_scan_normals.h"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace cairn::mapping {
namespace {

// Difference vector spanning the point along one image axis: next - previous, or a one-sided
// difference when one neighbour is missing or across a discontinuity.
std::optional<Eigen::Vector3d> tangent(const Eigen::Vector3d& p, const Eigen::Vector3d* previous,
                                       const Eigen::Vector3d* next, double max_distance) {
  auto usable = [&](const Eigen::Vector3d* q) {
    return q != nullptr && q->allFinite() && (*q - p).norm() <= max_distance && (*q - p).squaredNorm() > 0.0;
  };
  const bool has_previous = usable(previous);
  const bool has_next = usable(next);
  if (has_previous && has_next) return *next - *previous;
  if (has_next) return *next - p;
  if (has_previous) return p - *previous;
  return std::nullopt;
}

}  // namespace

void estimate_organized_normals(std::span<const Eigen::Vector3d> points, int rows, int columns,
                                const OrganizedNormalOptions& options, std::span<Eigen::Vector3d> normals) {
  if (rows < 0 || columns < 0 || points.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(columns) ||
      normals.size() != points.size()) {
    throw std::invalid_argument("estimate_organized_normals: points and normals must both hold rows * columns entries");
  }
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  auto at = [&](int r, int c) -> const Eigen::Vector3d* {
    if (r < 0 || r >= rows || c < 0 || c >= columns) return nullptr;
    return &points[static_cast<std::size_t>(r) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(c)];
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(c);
      normals[i] = nan;
      const Eigen::Vector3d& p = points[i];
      if (!p.allFinite()) continue;
      const auto horizontal = tangent(p, at(r, c - 1), at(r, c + 1), options.max_neighbor_distance_m);
      const auto vertical = tangent(p, at(r - 1, c), at(r + 1, c), options.max_neighbor_distance_m);
      if (!horizontal || !vertical) continue;
      const Eigen::Vector3d n = horizontal->cross(*vertical);
      const double scale = horizontal->norm() * vertical->norm();
      if (!(scale > 0.0) || n.norm() < options.min_sine * scale) continue;
      normals[i] = n.normalized();
    }
  }
}

}  // namespace cairn::mapping
