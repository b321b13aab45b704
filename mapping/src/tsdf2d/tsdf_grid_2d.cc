#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

#include <cmath>
#include <stdexcept>

namespace cairn::mapping {
namespace {

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

TsdfGrid2d::TsdfGrid2d(const TsdfGrid2dOptions& options)
    : resolution_m_(options.resolution_m), truncation_distance_m_(options.truncation_distance_m) {
  if (!(resolution_m_ > 0.0) || !std::isfinite(resolution_m_)) {
    throw std::invalid_argument("TsdfGrid2d: resolution_m must be > 0");
  }
  if (!(truncation_distance_m_ > 0.0) || !std::isfinite(truncation_distance_m_)) {
    throw std::invalid_argument("TsdfGrid2d: truncation_distance_m must be > 0");
  }
}

std::uint64_t TsdfGrid2d::block_key(const Eigen::Vector2i& block) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(block.x())) << 32U) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(block.y()));
}

const TsdfCell2d* TsdfGrid2d::find(const Eigen::Vector2i& index) const {
  const Eigen::Vector2i block(floor_div(index.x(), kBlockEdgeCells), floor_div(index.y(), kBlockEdgeCells));
  const auto it = blocks_.find(block_key(block));
  if (it == blocks_.end()) return nullptr;
  const int lx = index.x() - block.x() * kBlockEdgeCells;
  const int ly = index.y() - block.y() * kBlockEdgeCells;
  return &it->second->cells[ly * kBlockEdgeCells + lx];
}

TsdfCell2d& TsdfGrid2d::cell(const Eigen::Vector2i& index) {
  const Eigen::Vector2i block(floor_div(index.x(), kBlockEdgeCells), floor_div(index.y(), kBlockEdgeCells));
  std::unique_ptr<Block>& slot = blocks_[block_key(block)];
  if (!slot) slot = std::make_unique<Block>();
  const int lx = index.x() - block.x() * kBlockEdgeCells;
  const int ly = index.y() - block.y() * kBlockEdgeCells;
  return slot->cells[ly * kBlockEdgeCells + lx];
}

TsdfCell2d* TsdfGrid2d::block_cells(const Eigen::Vector2i& block) {
  std::unique_ptr<Block>& slot = blocks_[block_key(block)];
  if (!slot) slot = std::make_unique<Block>();
  return slot->cells;
}

const TsdfCell2d* TsdfGrid2d::find(const Eigen::Vector2i& index, BlockCursor& cursor) const {
  const Eigen::Vector2i block(floor_div(index.x(), kBlockEdgeCells), floor_div(index.y(), kBlockEdgeCells));
  if (!cursor.looked_up || block != cursor.block) {
    const auto it = blocks_.find(block_key(block));
    cursor.block = block;
    cursor.cells = it == blocks_.end() ? nullptr : it->second->cells;
    cursor.looked_up = true;
  }
  if (cursor.cells == nullptr) return nullptr;
  const int lx = index.x() - block.x() * kBlockEdgeCells;
  const int ly = index.y() - block.y() * kBlockEdgeCells;
  return &cursor.cells[ly * kBlockEdgeCells + lx];
}

TsdfCell2d& TsdfGrid2d::cell(const Eigen::Vector2i& index, BlockCursor& cursor) {
  const Eigen::Vector2i block(floor_div(index.x(), kBlockEdgeCells), floor_div(index.y(), kBlockEdgeCells));
  if (cursor.cells == nullptr || block != cursor.block) {
    std::unique_ptr<Block>& slot = blocks_[block_key(block)];
    if (!slot) slot = std::make_unique<Block>();
    cursor.block = block;
    cursor.cells = slot->cells;
    cursor.looked_up = true;
  }
  const int lx = index.x() - block.x() * kBlockEdgeCells;
  const int ly = index.y() - block.y() * kBlockEdgeCells;
  return cursor.cells[ly * kBlockEdgeCells + lx];
}

std::optional<TsdfSample2d> TsdfGrid2d::interpolate(const Eigen::Vector2d& p) const {
  // Continuous index relative to cell centres.
  const double qx = p.x() / resolution_m_ - 0.5;
  const double qy = p.y() / resolution_m_ - 0.5;
  const double fx0 = std::floor(qx);
  const double fy0 = std::floor(qy);
  const Eigen::Vector2i base(static_cast<int>(fx0), static_cast<int>(fy0));
  const double fx = qx - fx0;
  const double fy = qy - fy0;
  double v[2][2];
  const Eigen::Vector2i block(floor_div(base.x(), kBlockEdgeCells), floor_div(base.y(), kBlockEdgeCells));
  const int lx = base.x() - block.x() * kBlockEdgeCells;
  const int ly = base.y() - block.y() * kBlockEdgeCells;
  if (lx + 1 < kBlockEdgeCells && ly + 1 < kBlockEdgeCells) {
    // All four cells in one block (15 of 16 rows and columns): one hash look-up instead of four.
    const auto it = blocks_.find(block_key(block));
    if (it == blocks_.end()) return std::nullopt;
    const TsdfCell2d* row = &it->second->cells[ly * kBlockEdgeCells + lx];
    for (int dy = 0; dy < 2; ++dy, row += kBlockEdgeCells) {
      for (int dx = 0; dx < 2; ++dx) {
        if (!(row[dx].weight > 0.0F)) return std::nullopt;
        v[dy][dx] = row[dx].sdf_m;
      }
    }
  } else {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const TsdfCell2d* c = find(base + Eigen::Vector2i(dx, dy));
        if (c == nullptr || !(c->weight > 0.0F)) return std::nullopt;
        v[dy][dx] = c->sdf_m;
      }
    }
  }
  TsdfSample2d s;
  const double bottom = v[0][0] + fx * (v[0][1] - v[0][0]);
  const double top = v[1][0] + fx * (v[1][1] - v[1][0]);
  s.sdf_m = bottom + fy * (top - bottom);
  s.gradient.x() = ((1.0 - fy) * (v[0][1] - v[0][0]) + fy * (v[1][1] - v[1][0])) / resolution_m_;
  s.gradient.y() = (top - bottom) / resolution_m_;
  return s;
}

std::size_t TsdfGrid2d::known_cell_count() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) {
    for (const TsdfCell2d& c : block->cells) n += c.weight > 0.0F ? 1 : 0;
  }
  return n;
}

}  // namespace cairn::mapping
