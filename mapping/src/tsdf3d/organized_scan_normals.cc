#include "cairn/mapping/tsdf3d/organized_scan_normals.h"

#include <algorithm>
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

std::optional<Eigen::Vector3d> normal_of(const std::optional<Eigen::Vector3d>& horizontal,
                                         const std::optional<Eigen::Vector3d>& vertical, double min_sine) {
  if (!horizontal || !vertical) return std::nullopt;
  const Eigen::Vector3d n = horizontal->cross(*vertical);
  const double scale = horizontal->norm() * vertical->norm();
  if (!(scale > 0.0) || n.norm() < min_sine * scale) return std::nullopt;
  return n.normalized();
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
      if (const auto n = normal_of(horizontal, vertical, options.min_sine)) normals[i] = *n;
    }
  }
}

void RingScanNormalEstimator::estimate(std::span<const Eigen::Vector3f> points, std::span<const std::uint16_t> rings,
                                       std::span<const std::int64_t> times_ns, std::vector<Eigen::Vector3d>& normals) {
  if (rings.size() != points.size() || times_ns.size() != points.size()) {
    throw std::invalid_argument("RingScanNormalEstimator: points, rings and times must have the same size");
  }
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  normals.assign(points.size(), nan);
  for (auto& ring : by_ring_) ring.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (rings[i] >= by_ring_.size()) by_ring_.resize(static_cast<std::size_t>(rings[i]) + 1);
    by_ring_[rings[i]].push_back(static_cast<std::uint32_t>(i));
  }
  for (auto& ring : by_ring_) {
    std::stable_sort(ring.begin(), ring.end(), [&](std::uint32_t a, std::uint32_t b) { return times_ns[a] < times_ns[b]; });
  }
  const auto point = [&](std::uint32_t i) { return Eigen::Vector3d(points[i].cast<double>()); };
  // The point of `ring` nearest in time to t, or none.
  const auto nearest_in_ring = [&](std::size_t ring, std::int64_t t) -> std::optional<std::uint32_t> {
    if (ring >= by_ring_.size() || by_ring_[ring].empty()) return std::nullopt;
    const auto& r = by_ring_[ring];
    const auto after = std::lower_bound(r.begin(), r.end(), t, [&](std::uint32_t i, std::int64_t v) { return times_ns[i] < v; });
    if (after == r.begin()) return *after;
    if (after == r.end()) return *std::prev(after);
    const std::uint32_t before = *std::prev(after);
    return times_ns[*after] - t < t - times_ns[before] ? *after : before;
  };
  const double max_distance = options_.max_neighbor_distance_m;
  for (std::size_t ring = 0; ring < by_ring_.size(); ++ring) {
    const auto& r = by_ring_[ring];
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::uint32_t i = r[k];
      const Eigen::Vector3d p = point(i);
      if (!p.allFinite()) continue;
      std::optional<Eigen::Vector3d> previous, next, below, above;
      if (k > 0) previous = point(r[k - 1]);
      if (k + 1 < r.size()) next = point(r[k + 1]);
      if (ring > 0) {
        if (const auto j = nearest_in_ring(ring - 1, times_ns[i])) below = point(*j);
      }
      if (const auto j = nearest_in_ring(ring + 1, times_ns[i])) above = point(*j);
      const auto horizontal = tangent(p, previous ? &*previous : nullptr, next ? &*next : nullptr, max_distance);
      const auto vertical = tangent(p, below ? &*below : nullptr, above ? &*above : nullptr, max_distance);
      if (const auto n = normal_of(horizontal, vertical, options_.min_sine)) normals[i] = *n;
    }
  }
}

}  // namespace cairn::mapping
