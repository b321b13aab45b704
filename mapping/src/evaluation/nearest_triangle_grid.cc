#include "cairn/mapping/evaluation/nearest_triangle_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cairn/mapping/evaluation/point_triangle_distance.h"

namespace cairn::mapping {

NearestTriangleGrid::NearestTriangleGrid(const TriangleMesh& mesh, const NearestTriangleGridOptions& options)
    : mesh_(mesh), cell_size_m_(options.cell_size_m) {
  if (mesh.triangles.empty()) throw std::invalid_argument("NearestTriangleGrid: the mesh has no triangles");
  if (!(cell_size_m_ > 0.0)) throw std::invalid_argument("NearestTriangleGrid: cell size must be positive");
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = -lower;
  for (const auto& t : mesh.triangles) {
    for (const std::uint32_t v : t) {
      lower = lower.cwiseMin(mesh.vertices[v]);
      upper = upper.cwiseMax(mesh.vertices[v]);
    }
  }
  origin_ = lower;
  const auto cells_for = [&](double size) {
    return ((upper - lower) / size).array().floor().cast<int>().matrix() + Eigen::Vector3i::Ones();
  };
  cells_ = cells_for(cell_size_m_);
  while (static_cast<double>(cells_.x()) * cells_.y() * cells_.z() > static_cast<double>(options.max_cells)) {
    cell_size_m_ *= 2.0;
    cells_ = cells_for(cell_size_m_);
  }

  const auto cell_range = [&](const std::array<std::uint32_t, 3>& t, Eigen::Vector3i& first, Eigen::Vector3i& last) {
    Eigen::Vector3d lo = mesh.vertices[t[0]];
    Eigen::Vector3d hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[t[k]]);
      hi = hi.cwiseMax(mesh.vertices[t[k]]);
    }
    for (int axis = 0; axis < 3; ++axis) {
      first[axis] = std::clamp(static_cast<int>(std::floor((lo[axis] - origin_[axis]) / cell_size_m_)), 0, cells_[axis] - 1);
      last[axis] = std::clamp(static_cast<int>(std::floor((hi[axis] - origin_[axis]) / cell_size_m_)), 0, cells_[axis] - 1);
    }
  };
  // Two passes (count, then fill) build the compressed cell lists without per-cell vectors.
  const std::size_t cell_count = static_cast<std::size_t>(cells_.x()) * cells_.y() * cells_.z();
  cell_begin_.assign(cell_count + 1, 0);
  Eigen::Vector3i first;
  Eigen::Vector3i last;
  for (const auto& t : mesh.triangles) {
    cell_range(t, first, last);
    for (int z = first.z(); z <= last.z(); ++z)
      for (int y = first.y(); y <= last.y(); ++y)
        for (int x = first.x(); x <= last.x(); ++x) ++cell_begin_[cell_index(x, y, z) + 1];
  }
  for (std::size_t i = 0; i < cell_count; ++i) cell_begin_[i + 1] += cell_begin_[i];
  triangle_ids_.resize(cell_begin_.back());
  std::vector<std::uint32_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (std::uint32_t id = 0; id < mesh.triangles.size(); ++id) {
    cell_range(mesh.triangles[id], first, last);
    for (int z = first.z(); z <= last.z(); ++z)
      for (int y = first.y(); y <= last.y(); ++y)
        for (int x = first.x(); x <= last.x(); ++x) triangle_ids_[fill[cell_index(x, y, z)]++] = id;
  }
}

std::optional<NearestTriangle> NearestTriangleGrid::nearest(const Eigen::Vector3d& point, Query& query,
                                                            double max_distance_m) const {
  if (++query.stamp_ == 0) {  // stamp wrapped: forget all marks once every 2^32 queries
    std::fill(query.seen_.begin(), query.seen_.end(), 0);
    query.stamp_ = 1;
  }
  Eigen::Vector3i centre;
  for (int axis = 0; axis < 3; ++axis) {
    const double c = std::floor((point[axis] - origin_[axis]) / cell_size_m_);
    centre[axis] = static_cast<int>(std::clamp(c, 0.0, static_cast<double>(cells_[axis] - 1)));
  }
  const int max_ring = cells_.maxCoeff();
  std::optional<NearestTriangle> best;
  double best_distance = max_distance_m;
  const auto visit_cell = [&](int x, int y, int z) {
    const std::size_t cell = cell_index(x, y, z);
    for (std::uint32_t k = cell_begin_[cell]; k < cell_begin_[cell + 1]; ++k) {
      const std::uint32_t id = triangle_ids_[k];
      if (query.seen_[id] == query.stamp_) continue;
      query.seen_[id] = query.stamp_;
      const auto& t = mesh_.triangles[id];
      const double d = point_triangle_distance(point, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
      if (d <= best_distance) {
        best_distance = d;
        best = NearestTriangle{d, id};
      }
    }
  };
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Every cell of ring `ring + 1` and beyond is at least `ring` cells away from the point.
    if (static_cast<double>(ring - 1) * cell_size_m_ > best_distance) break;
    const int z0 = std::max(centre.z() - ring, 0);
    const int z1 = std::min(centre.z() + ring, cells_.z() - 1);
    const int y0 = std::max(centre.y() - ring, 0);
    const int y1 = std::min(centre.y() + ring, cells_.y() - 1);
    const int x0 = std::max(centre.x() - ring, 0);
    const int x1 = std::min(centre.x() + ring, cells_.x() - 1);
    for (int z = z0; z <= z1; ++z) {
      for (int y = y0; y <= y1; ++y) {
        const bool on_shell_yz = std::abs(z - centre.z()) == ring || std::abs(y - centre.y()) == ring;
        if (on_shell_yz) {
          for (int x = x0; x <= x1; ++x) visit_cell(x, y, z);
        } else {
          // Inside the shell in y and z: only the two x ends belong to this ring.
          if (centre.x() - ring >= 0) visit_cell(centre.x() - ring, y, z);
          if (ring > 0 && centre.x() + ring < cells_.x()) visit_cell(centre.x() + ring, y, z);
        }
      }
    }
  }
  return best;
}

}  // namespace cairn::mapping
