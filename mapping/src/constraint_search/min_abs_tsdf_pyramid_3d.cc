#include "cairn/mapping/constraint_search/min_abs_tsdf_pyramid_3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace cairn::mapping {
namespace {

// Packs a block coordinate (21 signed bits per axis, as in TsdfGrid3d) so candidate blocks can be
// sorted and deduplicated.
std::uint64_t pack(const Eigen::Vector3i& b) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21U) - 1U;
  const auto field = [](int v) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + (1 << 20))) & kMask; };
  return (field(b.z()) << 42U) | (field(b.y()) << 21U) | field(b.x());
}

Eigen::Vector3i unpack(std::uint64_t key) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 21U) - 1U;
  const auto field = [](std::uint64_t v) { return static_cast<int>(v) - (1 << 20); };
  return {field(key & kMask), field((key >> 21U) & kMask), field((key >> 42U) & kMask)};
}

// Block coordinates (per axis) holding a voxel v with v + o in block b, o in {0, shift}.
int axis_candidates(int b, int shift, int (&out)[3]) {
  constexpr int kEdge = MinAbsTsdfPyramid3d::kBlockEdge;
  int n = 0;
  out[n++] = b;
  const int lo = (kEdge * b - shift) >> 3;
  const int hi = (kEdge * b + kEdge - 1 - shift) >> 3;
  for (int c = lo; c <= hi; ++c) {
    if (c != b) out[n++] = c;
  }
  return n;
}

}  // namespace

MinAbsTsdfPyramid3d::MinAbsTsdfPyramid3d(const TsdfGrid3d& grid, int num_heights)
    : resolution_m_(grid.resolution_m()),
      tau_(static_cast<float>(grid.truncation_distance_m())),
      step_(grid.truncation_distance_m() / static_cast<double>(kTau)) {
  if (num_heights < 1 || num_heights > 12) {
    throw std::invalid_argument("MinAbsTsdfPyramid3d: num_heights must be in [1, 12]");
  }
  levels_.reserve(static_cast<std::size_t>(num_heights));

  // Height 0: quantise min(|sdf|, tau) of known voxels downwards; keep blocks with a value below tau.
  Level base;
  const double to_steps = static_cast<double>(kTau) / grid.truncation_distance_m();
  grid.for_each_block([&](const Eigen::Vector3i& coordinate, const TsdfGrid3d::Block& source) {
    Block block;
    block.fill(kTau);
    bool below_tau = false;
    for (int i = 0; i < kBlockVoxels; ++i) {
      const TsdfVoxel& v = source.voxels[i];
      if (!(v.weight > 0.0F)) continue;
      const double steps = std::floor(std::fabs(static_cast<double>(v.sdf_m)) * to_steps);
      if (!(steps < static_cast<double>(kTau))) continue;  // saturated (or NaN): reads tau
      // The grid's local offset has x fastest, then y, then z: the same as local_index().
      block[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::max(0.0, steps));
      below_tau = true;
    }
    if (!below_tau) return;
    base.blocks.push_back(block);
    base.block_coordinates.push_back(coordinate);
  });
  build_table(base);
  levels_.push_back(std::move(base));

  for (int h = 1; h < num_heights; ++h) {
    const Level& previous = levels_.back();
    const int shift = 1 << (h - 1);  // a cube of height h = eight cubes of height h - 1, shift apart
    std::vector<std::uint64_t> candidates;
    candidates.reserve(previous.blocks.size() * 8);
    for (const Eigen::Vector3i& b : previous.block_coordinates) {
      int xs[3];
      int ys[3];
      int zs[3];
      const int nx = axis_candidates(b.x(), shift, xs);
      const int ny = axis_candidates(b.y(), shift, ys);
      const int nz = axis_candidates(b.z(), shift, zs);
      for (int iz = 0; iz < nz; ++iz) {
        for (int iy = 0; iy < ny; ++iy) {
          for (int ix = 0; ix < nx; ++ix) candidates.push_back(pack({xs[ix], ys[iy], zs[iz]}));
        }
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

    Level level;
    for (const std::uint64_t key : candidates) {
      const Eigen::Vector3i coordinate = unpack(key);
      Block block;
      block.fill(kTau);
      // For each of the eight corners o, voxel v of this block takes the min with voxel v + o of the
      // previous height; the shifted block overlaps at most two source blocks per axis, each handled
      // as one sub-box with direct indexing.
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3i start = coordinate * kBlockEdge + Eigen::Vector3i((corner & 1) != 0 ? shift : 0,
                                                                                (corner & 2) != 0 ? shift : 0,
                                                                                (corner & 4) != 0 ? shift : 0);
        const Eigen::Vector3i source(start.x() >> 3, start.y() >> 3, start.z() >> 3);
        const Eigen::Vector3i skew(start.x() & 7, start.y() & 7, start.z() & 7);
        for (int part = 0; part < 8; ++part) {
          const Eigen::Vector3i second((part & 1) != 0 ? 1 : 0, (part & 2) != 0 ? 1 : 0, (part & 4) != 0 ? 1 : 0);
          // Part 0 of an axis: local l in [0, 8 - skew) reads l + skew; part 1: [8 - skew, 8) reads l + skew - 8.
          if ((second.array() == 1 && skew.array() == 0).any()) continue;
          const std::int32_t index = find_block(previous, source + second);
          if (index < 0) continue;  // all tau: cannot lower the min
          const Block& from = previous.blocks[static_cast<std::size_t>(index)];
          Eigen::Vector3i lo;
          Eigen::Vector3i hi;
          for (int a = 0; a < 3; ++a) {
            lo[a] = second[a] == 0 ? 0 : kBlockEdge - skew[a];
            hi[a] = second[a] == 0 ? kBlockEdge - skew[a] : kBlockEdge;
          }
          const Eigen::Vector3i read_offset = skew - second * kBlockEdge;
          for (int z = lo.z(); z < hi.z(); ++z) {
            for (int y = lo.y(); y < hi.y(); ++y) {
              const std::size_t to_row = static_cast<std::size_t>(kBlockEdge * (y + kBlockEdge * z));
              const std::size_t from_row = static_cast<std::size_t>(
                  read_offset.x() + kBlockEdge * ((y + read_offset.y()) + kBlockEdge * (z + read_offset.z())));
              for (int x = lo.x(); x < hi.x(); ++x) {
                const auto ux = static_cast<std::size_t>(x);
                block[to_row + ux] = std::min(block[to_row + ux], from[from_row + ux]);
              }
            }
          }
        }
      }
      if (std::all_of(block.begin(), block.end(), [](std::uint8_t v) { return v == kTau; })) continue;
      level.blocks.push_back(block);
      level.block_coordinates.push_back(coordinate);
    }
    build_table(level);
    levels_.push_back(std::move(level));
  }
}

void MinAbsTsdfPyramid3d::build_table(Level& level) {
  level.blocks.shrink_to_fit();
  level.block_coordinates.shrink_to_fit();
  level.table.clear();
  if (level.blocks.empty()) {
    level.table_origin.setZero();
    level.table_size.setZero();
    return;
  }
  Eigen::Vector3i lo = level.block_coordinates.front();
  Eigen::Vector3i hi = lo;
  for (const Eigen::Vector3i& b : level.block_coordinates) {
    lo = lo.cwiseMin(b);
    hi = hi.cwiseMax(b);
  }
  level.table_origin = lo;
  level.table_size = hi - lo + Eigen::Vector3i::Ones();
  level.table.assign(static_cast<std::size_t>(level.table_size.x()) * static_cast<std::size_t>(level.table_size.y()) *
                         static_cast<std::size_t>(level.table_size.z()),
                     -1);
  for (std::size_t i = 0; i < level.block_coordinates.size(); ++i) {
    const Eigen::Vector3i b = level.block_coordinates[i] - lo;
    level.table[static_cast<std::size_t>(b.x()) +
                static_cast<std::size_t>(level.table_size.x()) *
                    (static_cast<std::size_t>(b.y()) + static_cast<std::size_t>(level.table_size.y()) * static_cast<std::size_t>(b.z()))] =
        static_cast<std::int32_t>(i);
  }
}

std::size_t MinAbsTsdfPyramid3d::memory_bytes() const {
  std::size_t bytes = sizeof(*this) + levels_.capacity() * sizeof(Level);
  for (const Level& l : levels_) {
    bytes += l.table.capacity() * sizeof(std::int32_t) + l.blocks.capacity() * sizeof(Block) +
             l.block_coordinates.capacity() * sizeof(Eigen::Vector3i);
  }
  return bytes;
}

// The hot loop of the search: per point a block-table lookup and one load; the sum is kept in whole
// quantisation steps, so it is exact and independent of where the loop stops.
double MinAbsTsdfPyramid3d::mean_value_below(int height, std::span<const Eigen::Vector3i> voxels,
                                             const Eigen::Vector3i& offset, double cutoff) const {
  if (voxels.empty()) return tau_;
  const Level& l = levels_[static_cast<std::size_t>(height)];
  const double count = static_cast<double>(voxels.size());
  // Margin: sums this close to the limit are finished, so rounding never changes what passes.
  const double limit_steps = std::isfinite(cutoff) ? cutoff / step_ * count * (1.0 + 1e-9) + 1.0
                                                   : std::numeric_limits<double>::infinity();
  const auto limit = limit_steps < 9e18 ? static_cast<std::int64_t>(std::max(0.0, limit_steps))
                                        : std::numeric_limits<std::int64_t>::max();
  std::int64_t sum = 0;
  if (l.blocks.empty()) {
    sum = static_cast<std::int64_t>(kTau) * static_cast<std::int64_t>(voxels.size());
    return sum > limit ? std::numeric_limits<double>::infinity() : static_cast<double>(tau_);
  }
  const Eigen::Vector3i origin = l.table_origin;
  const auto sx = static_cast<unsigned>(l.table_size.x());
  const auto sy = static_cast<unsigned>(l.table_size.y());
  const auto sz = static_cast<unsigned>(l.table_size.z());
  const std::int32_t* table = l.table.data();
  const Block* blocks = l.blocks.data();
  // Consecutive voxels mostly share a block (see sort_by_block), so the table is read once per run.
  Eigen::Vector3i current(std::numeric_limits<int>::min(), 0, 0);
  const Block* block = nullptr;
  for (const Eigen::Vector3i& voxel : voxels) {
    const Eigen::Vector3i v = voxel + offset;
    const Eigen::Vector3i b(v.x() >> 3, v.y() >> 3, v.z() >> 3);
    if (b != current) {
      current = b;
      const auto bx = static_cast<unsigned>(b.x() - origin.x());
      const auto by = static_cast<unsigned>(b.y() - origin.y());
      const auto bz = static_cast<unsigned>(b.z() - origin.z());
      block = nullptr;
      if (bx < sx && by < sy && bz < sz) {
        const std::int32_t i = table[bx + sx * (by + static_cast<std::size_t>(sy) * bz)];
        if (i >= 0) block = blocks + i;
      }
    }
    sum += block != nullptr ? (*block)[static_cast<std::size_t>(local_index(v))] : kTau;
    if (sum > limit) return std::numeric_limits<double>::infinity();
  }
  return static_cast<double>(sum) * step_ / count;
}

double MinAbsTsdfPyramid3d::mean_value(int height, std::span<const Eigen::Vector3i> voxels,
                                       const Eigen::Vector3i& offset) const {
  return mean_value_below(height, voxels, offset, std::numeric_limits<double>::infinity());
}

std::vector<Eigen::Vector3i> discretize_scan(std::span<const Eigen::Vector3d> points_in_sensor,
                                             const Rigid3d& T_map_sensor, double resolution_m) {
  std::vector<Eigen::Vector3i> voxels;
  voxels.reserve(points_in_sensor.size());
  const Eigen::Matrix3d r = T_map_sensor.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_map_sensor.translation();
  for (const Eigen::Vector3d& p : points_in_sensor) {
    const Eigen::Vector3d q = (r * p + t) / resolution_m;
    voxels.emplace_back(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                        static_cast<int>(std::floor(q.z())));
  }
  return voxels;
}

void sort_by_block(std::vector<Eigen::Vector3i>& voxels) {
  const auto key = [](const Eigen::Vector3i& v) {
    return std::make_tuple(v.z() >> 3, v.y() >> 3, v.x() >> 3, v.z(), v.y(), v.x());
  };
  std::sort(voxels.begin(), voxels.end(),
            [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b) { return key(a) < key(b); });
}

}  // namespace cairn::mapping
