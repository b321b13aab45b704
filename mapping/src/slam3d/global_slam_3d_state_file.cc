#include "cairn/mapping/slam3d/global_slam_3d_state_file.h"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "../state_file/state_file_codec.h"

namespace cairn::mapping {
namespace {

constexpr std::string_view kMagic = "CAIRNS3D";
constexpr std::size_t kPoseBytes = 7 * 8;
constexpr std::size_t kBlockBytes = 3 * 4 + TsdfGrid3d::kBlockVoxels * 8;

using state_file::StateReader;
using state_file::StateWriter;

void write_pose(StateWriter& w, const Rigid3d& T) {
  for (int k = 0; k < 3; ++k) w.f64(T.translation()[k]);
  for (int k = 0; k < 4; ++k) w.f64(T.rotation().coeffs()[k]);  // x, y, z, w
}

// Seven finite f64s: translation, then quaternion x, y, z, w, whose norm must be near 1.
Rigid3d read_pose(StateReader& r, std::string_view field) {
  Eigen::Vector3d t;
  for (int k = 0; k < 3; ++k) t[k] = r.finite_f64(field);
  Eigen::Vector4d q;
  for (int k = 0; k < 4; ++k) q[k] = r.finite_f64(field);
  if (r.ok() && !(q.norm() > 0.5 && q.norm() < 2.0)) r.fail("not a unit quaternion before", field);
  if (!r.ok()) return Rigid3d();
  return Rigid3d(t, Eigen::Quaterniond(q[3], q[0], q[1], q[2]));
}

bool block_less(const TsdfBlockState3d& a, const TsdfBlockState3d& b) {
  return std::tie(a.index.x(), a.index.y(), a.index.z()) < std::tie(b.index.x(), b.index.y(), b.index.z());
}

std::vector<std::byte> encode(const GlobalSlam3dState& s) {
  StateWriter w;
  w.i32(s.map_level);
  w.size(s.levels.size());
  for (const TsdfLevelGeometry3d& g : s.levels) {
    w.f64(g.resolution_m);
    w.f64(g.truncation_distance_m);
  }
  w.size(s.sweeps.size());
  w.size(s.submaps.size());
  w.size(s.nodes.size());
  for (const GlobalSlam3dState::Sweep& sweep : s.sweeps) {
    w.u64(static_cast<std::uint64_t>(sweep.time.ns()));
    write_pose(w, sweep.T_local_base);
    w.size(sweep.graph_node);
    w.size(sweep.submaps.size());
    for (const std::size_t m : sweep.submaps) w.size(m);
    w.size(sweep.matching_points.size());
    for (const Eigen::Vector3f& p : sweep.matching_points) {
      for (int k = 0; k < 3; ++k) w.f32(p[k]);
    }
  }
  for (const GlobalSlam3dState::Submap& m : s.submaps) {
    write_pose(w, m.T_local_submap);
    w.size(m.graph_node);
    w.size(m.sweeps.size());
    for (const std::size_t sweep : m.sweeps) w.size(sweep);
    w.u8(static_cast<std::uint8_t>(m.map_state));
    if (!has_stored_levels(m.map_state)) continue;
    for (const std::vector<TsdfBlockState3d>& level : m.levels) {
      w.size(level.size());
      for (const TsdfBlockState3d& b : level) {
        for (int k = 0; k < 3; ++k) w.i32(b.index[k]);
        for (const TsdfVoxel& v : b.voxels) {
          w.f32(v.sdf_m);
          w.f32(v.weight);
        }
      }
    }
  }
  for (const GlobalSlam3dState::Node& n : s.nodes) {
    w.boolean(n.kind == PoseGraphNodeKind3d::kSubmap);
    write_pose(w, n.pose);
    w.boolean(n.fixed);
  }
  w.size(s.constraints.size());
  for (const PoseGraphConstraint3d& c : s.constraints) {
    w.size(c.from_node);
    w.size(c.to_node);
    write_pose(w, c.T_from_to);
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) w.f64(c.information(i, j));
    }
    w.u8(static_cast<std::uint8_t>(c.kind));
  }
  w.size(s.searched.size());
  for (const auto& [sweep, submap] : s.searched) {
    w.size(sweep);
    w.size(submap);
  }
  write_pose(w, s.T_world_local);
  for (const std::size_t c : {s.sweeps_since_solve, s.pending_closures, s.loop_closures, s.finished_submaps, s.searches,
                              s.rejected, s.failed_searches, s.dropped_searches, s.optimizations, s.failed_optimizations}) {
    w.size(c);
  }
  return std::move(w.bytes());
}

GlobalSlam3dState decode(StateReader& r) {
  GlobalSlam3dState s;
  s.map_level = r.i32("map_level");
  if (r.ok() && s.map_level < 0) r.fail("negative value before", "map_level");
  s.levels.resize(r.count("levels", 16));
  for (TsdfLevelGeometry3d& g : s.levels) {
    g.resolution_m = r.finite_f64("level.resolution_m");
    g.truncation_distance_m = r.finite_f64("level.truncation_distance_m");
    if (r.ok() && !(g.resolution_m > 0.0 && g.truncation_distance_m > 0.0)) r.fail("non-positive size before", "level");
  }
  s.sweeps.resize(r.count("sweep_count", 8 + kPoseBytes + 24));
  s.submaps.resize(r.count("submap_count", kPoseBytes + 17));
  s.nodes.resize(r.count("node_count", 2 + kPoseBytes));
  const std::size_t n_sweeps = s.sweeps.size();
  const std::size_t n_submaps = s.submaps.size();
  const std::size_t n_nodes = s.nodes.size();
  // Node kinds are read later: which node a sweep or submap names is checked once they are known.
  std::vector<std::pair<std::size_t, std::size_t>> node_refs;  // (node, offset of the reference)
  for (GlobalSlam3dState::Sweep& sweep : s.sweeps) {
    if (!r.ok()) break;
    sweep.time = Time::from_ns(static_cast<std::int64_t>(r.u64("sweep.time")));
    sweep.T_local_base = read_pose(r, "sweep.T_local_base");
    node_refs.emplace_back(0, r.offset());
    sweep.graph_node = r.index("sweep.graph_node", n_nodes);
    node_refs.back().first = sweep.graph_node;
    sweep.submaps.resize(r.count("sweep.submaps", 8));
    for (std::size_t& m : sweep.submaps) m = r.index("sweep.submaps", n_submaps);
    sweep.matching_points.resize(r.count("sweep.matching_points", 12));
    for (Eigen::Vector3f& p : sweep.matching_points) {
      for (int k = 0; k < 3; ++k) p[k] = r.f32("sweep.matching_points");
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> submap_node_refs;
  for (GlobalSlam3dState::Submap& m : s.submaps) {
    if (!r.ok()) break;
    m.T_local_submap = read_pose(r, "submap.T_local_submap");
    submap_node_refs.emplace_back(0, r.offset());
    m.graph_node = r.index("submap.graph_node", n_nodes);
    submap_node_refs.back().first = m.graph_node;
    m.sweeps.resize(r.count("submap.sweeps", 8));
    for (std::size_t& sweep : m.sweeps) sweep = r.index("submap.sweeps", n_sweeps);
    const std::uint8_t state = r.u8("submap.map_state");
    if (state > static_cast<std::uint8_t>(SubmapMapState3d::kActiveStored)) r.fail("bad value before", "submap.map_state");
    m.map_state = static_cast<SubmapMapState3d>(state);
    if (!has_stored_levels(m.map_state)) continue;
    if (s.levels.empty()) r.fail("stored submap without level geometry before", "submap.levels");
    m.levels.resize(s.levels.size());
    for (std::vector<TsdfBlockState3d>& level : m.levels) {
      level.resize(r.count("submap.level.blocks", kBlockBytes));
      for (std::size_t b = 0; b < level.size(); ++b) {
        for (int k = 0; k < 3; ++k) level[b].index[k] = r.i32("submap.level.block_index");
        for (TsdfVoxel& v : level[b].voxels) {
          v.sdf_m = r.f32("submap.level.voxels");
          v.weight = r.f32("submap.level.voxels");
        }
        if (r.ok() && b > 0 && !block_less(level[b - 1], level[b])) {
          r.fail("blocks not sorted or repeated before", "submap.level.block_index");
        }
      }
    }
  }
  for (GlobalSlam3dState::Node& n : s.nodes) {
    if (!r.ok()) break;
    n.kind = r.boolean("node.kind") ? PoseGraphNodeKind3d::kSubmap : PoseGraphNodeKind3d::kScan;
    n.pose = read_pose(r, "node.pose");
    n.fixed = r.boolean("node.fixed");
  }
  for (const auto& [node, at] : node_refs) {
    if (r.ok() && s.nodes[node].kind != PoseGraphNodeKind3d::kScan) r.fail_at(at, "sweep names a submap node", "sweep.graph_node");
  }
  for (const auto& [node, at] : submap_node_refs) {
    if (r.ok() && s.nodes[node].kind != PoseGraphNodeKind3d::kSubmap) {
      r.fail_at(at, "submap names a scan node", "submap.graph_node");
    }
  }
  s.constraints.resize(r.count("constraints", 16 + kPoseBytes + 36 * 8 + 1));
  for (PoseGraphConstraint3d& c : s.constraints) {
    if (!r.ok()) break;
    const std::size_t at = r.offset();
    c.from_node = r.index("constraint.from_node", n_nodes);
    c.to_node = r.index("constraint.to_node", n_nodes);
    if (r.ok() && c.from_node == c.to_node) r.fail_at(at, "constraint from a node to itself", "constraint.from_node");
    c.T_from_to = read_pose(r, "constraint.T_from_to");
    const std::size_t info_at = r.offset();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) c.information(i, j) = r.finite_f64("constraint.information");
    }
    if (r.ok() && (c.information != c.information.transpose() || c.information.llt().info() != Eigen::Success)) {
      r.fail_at(info_at, "information matrix not symmetric positive definite", "constraint.information");
    }
    const std::uint8_t kind = r.u8("constraint.kind");
    if (kind > static_cast<std::uint8_t>(PoseGraphConstraintKind3d::kLoopClosure)) r.fail("bad value before", "constraint.kind");
    c.kind = static_cast<PoseGraphConstraintKind3d>(kind);
  }
  s.searched.resize(r.count("searched", 16));
  for (auto& [sweep, submap] : s.searched) {
    sweep = r.index("searched.sweep", n_sweeps);
    submap = r.index("searched.submap", n_submaps);
  }
  s.T_world_local = read_pose(r, "T_world_local");
  for (std::size_t* c : {&s.sweeps_since_solve, &s.pending_closures, &s.loop_closures, &s.finished_submaps, &s.searches,
                         &s.rejected, &s.failed_searches, &s.dropped_searches, &s.optimizations, &s.failed_optimizations}) {
    *c = r.size("counters");
  }
  if (r.ok() && !r.at_end()) r.fail("trailing bytes after the payload", "end");
  return s;
}

}  // namespace

bool TsdfBlockState3d::operator==(const TsdfBlockState3d& o) const {
  if (index != o.index) return false;
  for (std::size_t k = 0; k < voxels.size(); ++k) {
    if (voxels[k].sdf_m != o.voxels[k].sdf_m || voxels[k].weight != o.voxels[k].weight) return false;
  }
  return true;
}

std::vector<TsdfBlockState3d> export_tsdf_blocks_3d(const TsdfGrid3d& grid) {
  std::vector<TsdfBlockState3d> blocks;
  blocks.reserve(grid.block_count());
  grid.for_each_block([&](const Eigen::Vector3i& index, const TsdfGrid3d::Block& block) {
    TsdfBlockState3d b;
    b.index = index;
    std::copy(std::begin(block.voxels), std::end(block.voxels), b.voxels.begin());
    blocks.push_back(b);
  });
  std::sort(blocks.begin(), blocks.end(), block_less);
  return blocks;
}

void import_tsdf_blocks_3d(const std::vector<TsdfBlockState3d>& blocks, TsdfGrid3d& grid) {
  for (const TsdfBlockState3d& b : blocks) {
    // voxel() of the block's first voxel allocates the block; its voxels are contiguous in grid order.
    TsdfVoxel* first = &grid.voxel(b.index * TsdfGrid3d::kBlockEdgeVoxels);
    std::copy(b.voxels.begin(), b.voxels.end(), first);
  }
}

MultiResolutionTsdf3d tsdf_from_levels_3d(const std::vector<TsdfLevelGeometry3d>& geometry,
                                          const std::vector<std::vector<TsdfBlockState3d>>& levels) {
  if (geometry.empty() || geometry.size() != levels.size()) {
    throw std::invalid_argument("tsdf_from_levels_3d: level count differs from the geometry");
  }
  MultiResolutionTsdf3dOptions o;
  o.finest_resolution_m = geometry[0].resolution_m;
  o.levels = static_cast<int>(geometry.size());
  o.level_scale = 2.0;  // placeholder: every level is replaced below with its exact geometry
  o.relative_truncation = geometry[0].truncation_distance_m / geometry[0].resolution_m;
  MultiResolutionTsdf3d map(o);
  for (std::size_t i = 0; i < geometry.size(); ++i) {
    TsdfGrid3d grid(TsdfGrid3dOptions{geometry[i].resolution_m, geometry[i].truncation_distance_m});
    import_tsdf_blocks_3d(levels[i], grid);
    map.mutable_level(static_cast<int>(i)) = std::move(grid);
  }
  return map;
}

Result<void> save_global_slam_3d_state(const std::filesystem::path& path, const GlobalSlam3dState& state) {
  return state_file::write_state_file(path, kMagic, kGlobalSlam3dStateFormatVersion, encode(state));
}

Result<GlobalSlam3dState> load_global_slam_3d_state(const std::filesystem::path& path) {
  // Version 1 is version 2 without the map state kActiveStored: read as it is.
  return state_file::load_state_file(path, kMagic, kGlobalSlam3dStateFormatVersion, "cairn 3D SLAM state file", decode,
                                     1);
}

}  // namespace cairn::mapping
