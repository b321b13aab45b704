#include "cairn/mapping/probability3d/probability_grid_3d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"

namespace cairn::mapping {

static_assert(TsdfGrid3d::kBlockEdgeVoxels == 8, "the probability grid shares the TSDF's block layout");

ProbabilityGrid3d::ProbabilityGrid3d(double resolution_m) : resolution_m_(resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("ProbabilityGrid3d: resolution_m must be > 0");
  }
}

Eigen::Vector3i ProbabilityGrid3d::voxel_index(const Eigen::Vector3d& p) const {
  return TsdfGrid3d::voxel_index(p, resolution_m_);
}

const ProbabilityGrid3d::Voxel* ProbabilityGrid3d::find(const Eigen::Vector3i& index) const {
  const Eigen::Vector3i block = TsdfGrid3d::block_of(index);
  const auto it = blocks_.find(TsdfGrid3d::block_key(block));
  if (it == blocks_.end()) return nullptr;
  return &it->second->voxels[TsdfGrid3d::local_offset(index, block)];
}

float ProbabilityGrid3d::probability(const Eigen::Vector3i& index) const {
  const Voxel* v = find(index);
  return v == nullptr ? 0.0F : v->probability;
}

void ProbabilityGrid3d::update(const Eigen::Vector3i& index, float observation, std::uint32_t insertion) {
  const Eigen::Vector3i block = TsdfGrid3d::block_of(index);
  std::unique_ptr<Block>& slot = blocks_[TsdfGrid3d::block_key(block)];
  if (!slot) slot = std::make_unique<Block>();
  Voxel& v = slot->voxels[TsdfGrid3d::local_offset(index, block)];
  if (v.insertion == insertion + 1) return;
  v.insertion = insertion + 1;
  float p = observation;
  if (v.probability > 0.0F) {
    const float odds = v.probability / (1.0F - v.probability) * (observation / (1.0F - observation));
    p = odds / (1.0F + odds);
  }
  v.probability = std::clamp(p, kMinProbability, kMaxProbability);
}

ProbabilitySample3d ProbabilityGrid3d::interpolate(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d q = point / resolution_m_ - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d f0 = q.array().floor();
  const Eigen::Vector3i base = f0.cast<int>();
  const Eigen::Vector3d f = q - f0;
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const float p = probability(base + Eigen::Vector3i(dx, dy, dz));
        c[dx][dy][dz] = p > 0.0F ? p : kMinProbability;
      }
    }
  }
  // Along x, then y, then z; the gradient from the same corners.
  const auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  double c_yz[2][2];
  double dx_yz[2][2];
  for (int dy = 0; dy < 2; ++dy) {
    for (int dz = 0; dz < 2; ++dz) {
      c_yz[dy][dz] = lerp(c[0][dy][dz], c[1][dy][dz], f.x());
      dx_yz[dy][dz] = c[1][dy][dz] - c[0][dy][dz];
    }
  }
  const double c_z0 = lerp(c_yz[0][0], c_yz[1][0], f.y());
  const double c_z1 = lerp(c_yz[0][1], c_yz[1][1], f.y());
  ProbabilitySample3d s;
  s.probability = lerp(c_z0, c_z1, f.z());
  const double gx = lerp(lerp(dx_yz[0][0], dx_yz[1][0], f.y()), lerp(dx_yz[0][1], dx_yz[1][1], f.y()), f.z());
  const double gy = lerp(c_yz[1][0] - c_yz[0][0], c_yz[1][1] - c_yz[0][1], f.z());
  const double gz = c_z1 - c_z0;
  s.gradient = Eigen::Vector3d(gx, gy, gz) / resolution_m_;
  return s;
}

std::size_t ProbabilityGrid3d::known_voxel_count() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) {
    for (const Voxel& v : block->voxels) n += v.probability > 0.0F ? 1 : 0;
  }
  return n;
}

}  // namespace cairn::mapping
