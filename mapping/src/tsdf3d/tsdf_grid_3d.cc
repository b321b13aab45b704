#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"

#include <cmath>
#include <stdexcept>

namespace cairn::mapping {
namespace {

constexpr std::uint64_t kCoordinateMask = (1ULL << 21U) - 1U;

}  // namespace

TsdfGrid3d::TsdfGrid3d(const TsdfGrid3dOptions& options)
    : resolution_m_(options.resolution_m), truncation_distance_m_(options.truncation_distance_m) {
  if (!(resolution_m_ > 0.0) || !std::isfinite(resolution_m_)) {
    throw std::invalid_argument("TsdfGrid3d: resolution_m must be > 0");
  }
  if (!(truncation_distance_m_ > 0.0) || !std::isfinite(truncation_distance_m_)) {
    throw std::invalid_argument("TsdfGrid3d: truncation_distance_m must be > 0");
  }
}

std::uint64_t TsdfGrid3d::block_key(const Eigen::Vector3i& b) {
  return ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(b.x())) & kCoordinateMask) << 42U) |
         ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(b.y())) & kCoordinateMask) << 21U) |
         (static_cast<std::uint64_t>(static_cast<std::uint32_t>(b.z())) & kCoordinateMask);
}

Eigen::Vector3i TsdfGrid3d::block_coordinate(std::uint64_t key) {
  auto unpack = [](std::uint64_t bits) {
    // Sign-extend the 21-bit field.
    const std::int64_t v = static_cast<std::int64_t>(bits << 43U) >> 43U;
    return static_cast<int>(v);
  };
  return {unpack((key >> 42U) & kCoordinateMask), unpack((key >> 21U) & kCoordinateMask), unpack(key & kCoordinateMask)};
}

const TsdfVoxel* TsdfGrid3d::find(const Eigen::Vector3i& index) const {
  const Eigen::Vector3i block = block_of(index);
  const auto it = blocks_.find(block_key(block));
  if (it == blocks_.end()) return nullptr;
  return &it->second->voxels[local_offset(index, block)];
}

TsdfVoxel& TsdfGrid3d::voxel(const Eigen::Vector3i& index) {
  const Eigen::Vector3i block = block_of(index);
  std::unique_ptr<Block>& slot = blocks_[block_key(block)];
  if (!slot) slot = std::make_unique<Block>();
  return slot->voxels[local_offset(index, block)];
}

std::optional<TsdfSample3d> TsdfGrid3d::interpolate(const Eigen::Vector3d& p) const {
  // Continuous index relative to voxel centres.
  const Eigen::Vector3d q = p / resolution_m_ - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d f0 = q.array().floor();
  const Eigen::Vector3i base = f0.cast<int>();
  const Eigen::Vector3d f = q - f0;
  // The eight corners usually share one block: look it up once.
  const Eigen::Vector3i base_block = block_of(base);
  const Block* cached = nullptr;
  if (const auto it = blocks_.find(block_key(base_block)); it != blocks_.end()) cached = it->second.get();
  double v[2][2][2];  // [dz][dy][dx]
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const Eigen::Vector3i idx = base + Eigen::Vector3i(dx, dy, dz);
        const Eigen::Vector3i block = block_of(idx);
        const TsdfVoxel* voxel = nullptr;
        if (block == base_block) {
          if (cached != nullptr) voxel = &cached->voxels[local_offset(idx, block)];
        } else {
          voxel = find(idx);
        }
        if (voxel == nullptr || !(voxel->weight > 0.0F)) return std::nullopt;
        v[dz][dy][dx] = voxel->sdf_m;
      }
    }
  }
  // Interpolate along x, then y, then z; derivatives by the product rule.
  double c[2][2];
  double cx[2][2];  // d/dfx of the x-interpolated values
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      c[dz][dy] = v[dz][dy][0] + f.x() * (v[dz][dy][1] - v[dz][dy][0]);
      cx[dz][dy] = v[dz][dy][1] - v[dz][dy][0];
    }
  }
  const double c0 = c[0][0] + f.y() * (c[0][1] - c[0][0]);
  const double c1 = c[1][0] + f.y() * (c[1][1] - c[1][0]);
  const double c0x = cx[0][0] + f.y() * (cx[0][1] - cx[0][0]);
  const double c1x = cx[1][0] + f.y() * (cx[1][1] - cx[1][0]);
  TsdfSample3d s;
  s.sdf_m = c0 + f.z() * (c1 - c0);
  s.gradient.x() = (c0x + f.z() * (c1x - c0x)) / resolution_m_;
  s.gradient.y() = ((1.0 - f.z()) * (c[0][1] - c[0][0]) + f.z() * (c[1][1] - c[1][0])) / resolution_m_;
  s.gradient.z() = (c1 - c0) / resolution_m_;
  return s;
}

std::size_t TsdfGrid3d::known_voxel_count() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) {
    for (const TsdfVoxel& voxel : block->voxels) n += voxel.weight > 0.0F ? 1 : 0;
  }
  return n;
}

TsdfGrid3d TsdfGrid3d::clone() const {
  TsdfGrid3d copy(TsdfGrid3dOptions{resolution_m_, truncation_distance_m_});
  copy.blocks_.reserve(blocks_.size());
  for (const auto& [key, block] : blocks_) copy.blocks_.emplace(key, std::make_unique<Block>(*block));
  return copy;
}

std::size_t TsdfGrid3d::memory_bytes() const {
  // Node: key, pointer, next pointer, cached hash; plus the bucket array.
  constexpr std::size_t kNodeBytes = 4 * sizeof(void*);
  return blocks_.size() * (sizeof(Block) + kNodeBytes) + blocks_.bucket_count() * sizeof(void*);
}

}  // namespace cairn::mapping
