#include "cairn/mapping/chunked_point_cloud_map.h"

#include <limits>
#include <stdexcept>

namespace cairn::mapping {
namespace {

// One point per voxel, in the accumulator's frame.
void copy_voxels(const VoxelPointCloudAccumulator& voxels, PointCloud& out) {
  out.clear();
  out.reserve(voxels.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const VoxelPoint p = voxels.point(i);
    out.push_back(p.position_in_map, 0, p.intensity, 0);
  }
}

// The assembled map's filter: the chunks' voxel size and max_points, no range filter (chunk clouds are in
// their anchor's frame: ranges were applied on insertion).
VoxelAccumulatorOptions assembly_options(VoxelAccumulatorOptions o) {
  o.min_range_m = 0.0;
  o.max_range_m = std::numeric_limits<double>::infinity();
  return o;
}

}  // namespace

ChunkedPointCloudMap::ChunkedPointCloudMap(const ChunkedPointCloudMapOptions& options) : options_(options) {
  if (options.sweeps_per_chunk == 0) throw std::invalid_argument("ChunkedPointCloudMap: sweeps_per_chunk must be >= 1");
  (void)VoxelPointCloudAccumulator(options.voxels);  // validates the voxel options now
}

void ChunkedPointCloudMap::insert(std::size_t sweep_index, const PointCloud& cloud_in_base, const Rigid3d& T_local_base) {
  if (chunks_.empty() || chunks_.back().sweeps >= options_.sweeps_per_chunk) {
    if (!chunks_.empty()) seal(chunks_.back());
    Chunk c;
    c.anchor_sweep_index = sweep_index;
    c.T_anchor_local = T_local_base.inverse();
    c.open = std::make_unique<VoxelPointCloudAccumulator>(options_.voxels);
    chunks_.push_back(std::move(c));
  }
  Chunk& c = chunks_.back();
  c.open->insert(cloud_in_base, c.T_anchor_local * T_local_base);
  ++c.sweeps;
}

void ChunkedPointCloudMap::seal(Chunk& chunk) const {
  if (!chunk.open) return;
  auto sealed = std::make_shared<PointCloud>();
  copy_voxels(*chunk.open, *sealed);
  chunk.sealed = std::move(sealed);
  chunk.open.reset();
}

VoxelPointCloudAccumulator ChunkedPointCloudMap::assemble(const ChunkPlacement& T_world_anchor,
                                                          std::size_t reserve_voxels) const {
  VoxelPointCloudAccumulator out(assembly_options(options_.voxels));
  if (reserve_voxels > 0) out.reserve(reserve_voxels);
  PointCloud open_points;
  for (const Chunk& c : chunks_) {
    const std::optional<Rigid3d> T = T_world_anchor(c.anchor_sweep_index);
    if (!T) continue;
    if (c.open) {
      copy_voxels(*c.open, open_points);
      out.insert(open_points, *T);
    } else {
      out.insert(*c.sealed, *T);
    }
  }
  return out;
}

ChunkedPointCloudMap::Snapshot ChunkedPointCloudMap::snapshot() const {
  Snapshot s;
  s.voxels_ = options_.voxels;
  s.chunks_.reserve(chunks_.size());
  for (const Chunk& c : chunks_) {
    if (c.open) {
      auto open = std::make_shared<PointCloud>();
      copy_voxels(*c.open, *open);
      s.chunks_.push_back({c.anchor_sweep_index, std::move(open)});
    } else {
      s.chunks_.push_back({c.anchor_sweep_index, c.sealed});
    }
  }
  return s;
}

VoxelPointCloudAccumulator ChunkedPointCloudMap::Snapshot::assemble(const ChunkPlacement& T_world_anchor,
                                                                    std::size_t reserve_voxels) const {
  VoxelPointCloudAccumulator out(assembly_options(voxels_));
  if (reserve_voxels > 0) out.reserve(reserve_voxels);
  for (const Chunk& c : chunks_) {
    if (const std::optional<Rigid3d> T = T_world_anchor(c.anchor_sweep_index)) out.insert(*c.points, *T);
  }
  return out;
}

std::size_t ChunkedPointCloudMap::point_count() const {
  std::size_t n = 0;
  for (const Chunk& c : chunks_) n += c.open ? c.open->size() : c.sealed->size();
  return n;
}

std::size_t ChunkedPointCloudMap::memory_bytes() const {
  std::size_t bytes = 0;
  for (const Chunk& c : chunks_) {
    if (c.open) {
      bytes += c.open->stats().memory_bytes;
    } else {
      bytes += c.sealed->size() * (sizeof(Eigen::Vector3f) + sizeof(std::int64_t) + sizeof(float) + sizeof(std::uint16_t));
    }
  }
  return bytes;
}

}  // namespace cairn::mapping
