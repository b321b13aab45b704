#pragma once
// Nearest-triangle queries on a static mesh through a uniform grid: every triangle is listed in each
// cell its axis-aligned bounding box overlaps; a query visits cells in growing Chebyshev rings around
// the point's cell (clamped into the grid for points outside) and stops once no unvisited cell can be
// closer than the best exact point-to-triangle distance found (cells of ring k are at least
// (k - 1) * cell_size away). The answer is exact, identical to a brute-force scan over all triangles.
//
// The mesh must outlive the grid. Queries are const but use a per-query scratch (`Query`), so any
// number of threads may query at once, each with its own Query.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cairn/mapping/evaluation/triangle_mesh.h"

namespace cairn::mapping {

struct NearestTriangleGridOptions {
  double cell_size_m = 0.5;          // edge of a grid cell
  std::size_t max_cells = 1U << 23;  // the cell edge grows (doubling) until the grid fits this many cells
};

struct NearestTriangle {
  double distance_m = 0.0;
  std::uint32_t triangle = 0;  // index into mesh.triangles
};

class NearestTriangleGrid {
 public:
  // Throws std::invalid_argument for a mesh without triangles or a non-positive cell size.
  explicit NearestTriangleGrid(const TriangleMesh& mesh, const NearestTriangleGridOptions& options = {});

  // Scratch of one querying thread: marks triangles already measured during the current query.
  class Query {
   public:
    explicit Query(const NearestTriangleGrid& grid) : seen_(grid.mesh_.triangles.size(), 0) {}

   private:
    friend class NearestTriangleGrid;
    std::vector<std::uint32_t> seen_;
    std::uint32_t stamp_ = 0;
  };

  // Nearest triangle to `point`, or nullopt if none is within `max_distance_m`.
  std::optional<NearestTriangle> nearest(const Eigen::Vector3d& point, Query& query,
                                         double max_distance_m = std::numeric_limits<double>::infinity()) const;

  double cell_size_m() const { return cell_size_m_; }

 private:
  const TriangleMesh& mesh_;
  double cell_size_m_ = 0.0;
  Eigen::Vector3d origin_;                    // lower corner of cell (0, 0, 0)
  Eigen::Vector3i cells_;                     // cells per axis
  std::vector<std::uint32_t> cell_begin_;     // CSR: triangles of cell i are triangle_ids_[begin[i], begin[i+1])
  std::vector<std::uint32_t> triangle_ids_;

  std::size_t cell_index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * cells_.y() + y) * cells_.x() + x;
  }
};

}  // namespace cairn::mapping
