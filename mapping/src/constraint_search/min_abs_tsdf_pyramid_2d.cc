#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_2d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cairn::mapping {

std::optional<CellBox2d> known_cell_bounds(const TsdfGrid2d& grid, double probe_half_extent_m) {
  constexpr int kEdge = TsdfGrid2d::kBlockEdgeCells;
  const int blocks = static_cast<int>(std::ceil(std::max(0.0, probe_half_extent_m) / (grid.resolution_m() * kEdge)));
  std::optional<CellBox2d> box;
  for (int by = -blocks; by <= blocks; ++by) {
    for (int bx = -blocks; bx <= blocks; ++bx) {
      if (grid.find({bx * kEdge, by * kEdge}) == nullptr) continue;  // block not allocated
      for (int ly = 0; ly < kEdge; ++ly) {
        for (int lx = 0; lx < kEdge; ++lx) {
          const Eigen::Vector2i c(bx * kEdge + lx, by * kEdge + ly);
          const TsdfCell2d* cell = grid.find(c);
          if (cell == nullptr || !(cell->weight > 0.0F)) continue;
          if (!box) {
            box = CellBox2d{c, c};
          } else {
            box->min = box->min.cwiseMin(c);
            box->max = box->max.cwiseMax(c);
          }
        }
      }
    }
  }
  return box;
}

MinAbsTsdfPyramid2d::MinAbsTsdfPyramid2d(const TsdfGrid2d& grid, const CellBox2d& box, int num_heights)
    : resolution_m_(grid.resolution_m()), tau_(static_cast<float>(grid.truncation_distance_m())), box_(box) {
  if (num_heights < 1 || num_heights > 16) {
    throw std::invalid_argument("MinAbsTsdfPyramid2d: num_heights must be in [1, 16]");
  }
  if (box.width() < 1 || box.height() < 1) throw std::invalid_argument("MinAbsTsdfPyramid2d: empty cell box");

  Level base;
  base.origin_x = box.min.x();
  base.origin_y = box.min.y();
  base.width = box.width();
  base.height = box.height();
  const std::size_t cells = static_cast<std::size_t>(base.width) * static_cast<std::size_t>(base.height);
  base.values.assign(cells, tau_);
  known_.assign(cells, 0);
  for (int y = 0; y < base.height; ++y) {
    for (int x = 0; x < base.width; ++x) {
      const TsdfCell2d* c = grid.find({base.origin_x + x, base.origin_y + y});
      if (c == nullptr || !(c->weight > 0.0F)) continue;
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(base.width) + static_cast<std::size_t>(x);
      base.values[i] = std::min(std::fabs(c->sdf_m), tau_);
      known_[i] = 1;
    }
  }
  levels_.push_back(std::move(base));

  for (int h = 1; h < num_heights; ++h) {
    const int shift = 1 << (h - 1);  // window of height h = two windows of height h - 1, shift apart
    const int margin = (1 << h) - 1;
    Level level;
    level.origin_x = box.min.x() - margin;
    level.origin_y = box.min.y() - margin;
    level.width = box.width() + margin;
    level.height = box.height() + margin;
    level.values.resize(static_cast<std::size_t>(level.width) * static_cast<std::size_t>(level.height));
    const int prev = h - 1;
    for (int y = 0; y < level.height; ++y) {
      const int cy = level.origin_y + y;
      for (int x = 0; x < level.width; ++x) {
        const int cx = level.origin_x + x;
        const float v = std::min(std::min(value(prev, {cx, cy}), value(prev, {cx + shift, cy})),
                                 std::min(value(prev, {cx, cy + shift}), value(prev, {cx + shift, cy + shift})));
        level.values[static_cast<std::size_t>(y) * static_cast<std::size_t>(level.width) + static_cast<std::size_t>(x)] = v;
      }
    }
    levels_.push_back(std::move(level));
  }
}

bool MinAbsTsdfPyramid2d::known(const Eigen::Vector2i& cell) const {
  const int x = cell.x() - box_.min.x();
  const int y = cell.y() - box_.min.y();
  if (x < 0 || y < 0 || x >= box_.width() || y >= box_.height()) return false;
  return known_[static_cast<std::size_t>(y) * static_cast<std::size_t>(box_.width()) + static_cast<std::size_t>(x)] != 0;
}

std::vector<Eigen::Vector2i> discretize_scan(std::span<const Eigen::Vector2d> points_in_sensor,
                                             const Rigid2d& T_map_sensor, double resolution_m) {
  std::vector<Eigen::Vector2i> cells;
  cells.reserve(points_in_sensor.size());
  const Eigen::Matrix2d r = T_map_sensor.rotation_matrix();
  const Eigen::Vector2d& t = T_map_sensor.translation();
  for (const Eigen::Vector2d& p : points_in_sensor) {
    const Eigen::Vector2d q = (r * p + t) / resolution_m;
    cells.emplace_back(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())));
  }
  return cells;
}

double mean_pyramid_value(const MinAbsTsdfPyramid2d& pyramid, int height, std::span<const Eigen::Vector2i> scan_cells,
                          const Eigen::Vector2i& offset) {
  if (scan_cells.empty()) return pyramid.truncation_distance_m();
  double sum = 0.0;
  for (const Eigen::Vector2i& c : scan_cells) sum += pyramid.value(height, c + offset);
  return sum / static_cast<double>(scan_cells.size());
}

double mean_pyramid_value_below(const MinAbsTsdfPyramid2d& pyramid, int height,
                                std::span<const Eigen::Vector2i> scan_cells, const Eigen::Vector2i& offset,
                                double cutoff) {
  if (scan_cells.empty()) return pyramid.truncation_distance_m();
  return pyramid.mean_value_below(height, scan_cells, offset, cutoff);
}

// The hot loop of the search: one level, its origin folded into the offset, unsigned compares for
// the box test (a negative index wraps to a large one); the same sum, in the same order, as value().
double MinAbsTsdfPyramid2d::mean_value_below(int height, std::span<const Eigen::Vector2i> cells,
                                             const Eigen::Vector2i& offset, double cutoff) const {
  if (cells.empty()) return tau_;
  const Level& l = levels_[static_cast<std::size_t>(height)];
  const int ox = offset.x() - l.origin_x;
  const int oy = offset.y() - l.origin_y;
  const auto width = static_cast<unsigned>(l.width);
  const auto rows = static_cast<unsigned>(l.height);
  const float* values = l.values.data();
  const double count = static_cast<double>(cells.size());
  // Margin: sums this close to the limit are finished, so rounding never changes what passes.
  const double limit = std::isfinite(cutoff) ? cutoff * count * (1.0 + 1e-9) + 1e-9
                                             : std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const Eigen::Vector2i& c : cells) {
    const auto x = static_cast<unsigned>(c.x() + ox);
    const auto y = static_cast<unsigned>(c.y() + oy);
    sum += x < width && y < rows ? values[static_cast<std::size_t>(y) * width + x] : tau_;
    if (sum > limit) return std::numeric_limits<double>::infinity();
  }
  return sum / count;
}

}  // namespace cairn::mapping
