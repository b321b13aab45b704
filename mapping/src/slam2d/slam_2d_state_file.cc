#include "cairn/mapping/slam2d/slam_2d_state_file.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "../state_file/state_file_codec.h"

namespace cairn::mapping {
namespace {

using state_file::StateReader;
using state_file::StateWriter;

constexpr std::string_view kMagic = "CAIRNS2D";
constexpr std::uint64_t kNone = ~std::uint64_t{0};  // encodes an empty optional index

void write_optional_index(StateWriter& w, const std::optional<std::size_t>& v) { w.u64(v ? *v : kNone); }

std::optional<std::size_t> read_optional_index(StateReader& r, std::string_view field) {
  const std::uint64_t v = r.u64(field);
  if (v == kNone) return std::nullopt;
  return static_cast<std::size_t>(v);
}

void write_pose(StateWriter& w, const Rigid2d& T) {
  w.f64(T.translation().x());
  w.f64(T.translation().y());
  w.f64(T.angle_rad());
}

Rigid2d read_pose(StateReader& r, std::string_view field) {
  const double x = r.f64(field);
  const double y = r.f64(field);
  const double theta = r.f64(field);
  return Rigid2d({x, y}, theta);
}

void write_box(StateWriter& w, const Eigen::AlignedBox2i& b) {
  w.i32(b.min().x());
  w.i32(b.min().y());
  w.i32(b.max().x());
  w.i32(b.max().y());
}

Eigen::AlignedBox2i read_box(StateReader& r, std::string_view field) {
  Eigen::AlignedBox2i b;
  b.min().x() = r.i32(field);
  b.min().y() = r.i32(field);
  b.max().x() = r.i32(field);
  b.max().y() = r.i32(field);
  return b;
}

constexpr std::size_t kCellsPerBlock = TsdfGrid2d::kBlockEdgeCells * TsdfGrid2d::kBlockEdgeCells;

void write_blocks(StateWriter& w, const std::vector<TsdfBlockState2d>& blocks) {
  w.size(blocks.size());
  for (const TsdfBlockState2d& b : blocks) {
    w.i32(b.index.x());
    w.i32(b.index.y());
    for (const TsdfCell2d& c : b.cells) {
      w.f32(c.sdf_m);
      w.f32(c.weight);
    }
  }
}

std::vector<TsdfBlockState2d> read_blocks(StateReader& r, std::string_view field) {
  std::vector<TsdfBlockState2d> blocks(r.count(field, 8 + kCellsPerBlock * 8));
  for (TsdfBlockState2d& b : blocks) {
    b.index.x() = r.i32(field);
    b.index.y() = r.i32(field);
    for (TsdfCell2d& c : b.cells) {
      c.sdf_m = r.f32(field);
      c.weight = r.f32(field);
    }
  }
  return blocks;
}

void write_optional_pose(StateWriter& w, const std::optional<Rigid2d>& T) {
  w.boolean(T.has_value());
  write_pose(w, T.value_or(Rigid2d()));
}

std::optional<Rigid2d> read_optional_pose(StateReader& r, std::string_view field) {
  const bool present = r.boolean(field);
  const Rigid2d T = read_pose(r, field);
  if (!present) return std::nullopt;
  return T;
}

std::vector<std::byte> encode(const Slam2dState& s) {
  StateWriter w;
  w.f64(s.fine_resolution_m);
  w.f64(s.coarse_resolution_m);
  w.f64(s.truncation_cells);
  w.size(s.insertions_per_submap);

  w.size(s.local.active_submaps.size());
  for (const std::size_t a : s.local.active_submaps) w.size(a);
  write_optional_pose(w, s.local.last_odometry);
  write_pose(w, s.local.last_T_local_sensor);
  write_optional_pose(w, s.local.last_inserted_pose);
  w.i64(s.local.last_inserted_stamp.ns());
  w.size(s.local.scans);
  w.size(s.local.matched_scans);

  w.size(s.submaps.size());
  for (const SubmapState2d& m : s.submaps) {
    write_pose(w, m.T_local_submap);
    w.size(m.insertions);
    write_box(w, m.fine_bounds);
    write_box(w, m.coarse_bounds);
    write_blocks(w, m.fine_blocks);
    write_blocks(w, m.coarse_blocks);
  }

  w.size(s.scans.size());
  for (const Slam2dState::Scan& scan : s.scans) {
    w.i64(scan.stamp.ns());
    write_pose(w, scan.T_local_sensor);
    write_pose(w, scan.odometry);
    write_optional_index(w, scan.node_scan);
    write_optional_index(w, scan.anchor);
    write_pose(w, scan.T_anchor_scan);
  }
  w.size(s.node_scans.size());
  for (const Slam2dState::NodeScan& n : s.node_scans) {
    w.size(n.graph_node);
    w.size(n.scan);
    write_pose(w, n.T_local_sensor);
    w.size(n.points.size());
    for (const Eigen::Vector2d& p : n.points) {
      w.f64(p.x());
      w.f64(p.y());
    }
  }
  w.size(s.submap_records.size());
  for (const Slam2dState::SubmapRecord& m : s.submap_records) {
    w.size(m.graph_node);
    w.boolean(m.finished);
    w.size(m.node_scans.size());
    for (const std::size_t n : m.node_scans) w.size(n);
  }
  w.size(s.graph_nodes.size());
  for (const Slam2dState::GraphNode& n : s.graph_nodes) {
    w.boolean(n.kind == PoseGraphNodeKind2d::kSubmap);
    for (int k = 0; k < 3; ++k) w.f64(n.x_y_theta[k]);
    w.boolean(n.fixed);
  }
  w.size(s.constraints.size());
  for (const PoseGraphConstraint2d& c : s.constraints) {
    w.size(c.from_node);
    w.size(c.to_node);
    write_pose(w, c.T_from_to);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) w.f64(c.information(i, j));
    }
    w.u8(static_cast<std::uint8_t>(c.kind));
  }
  w.size(s.pending_matches.size());
  for (const Slam2dState::Match& m : s.pending_matches) {
    w.size(m.submap);
    w.size(m.node_scan);
    write_pose(w, m.T_submap_sensor);
  }
  write_pose(w, s.T_global_local);
  w.size(s.newest_closure_node.size());
  for (const std::optional<std::size_t>& n : s.newest_closure_node) write_optional_index(w, n);
  w.size(s.pending_closures);
  w.size(s.nodes_at_last_optimization);
  w.size(s.finished_submaps);
  w.size(s.loop_closures);
  w.size(s.optimizations);
  w.size(s.search_jobs);
  w.size(s.connected_search_jobs);
  return std::move(w.bytes());
}

Slam2dState decode(StateReader& r) {
  Slam2dState s;
  s.fine_resolution_m = r.f64("fine_resolution_m");
  s.coarse_resolution_m = r.f64("coarse_resolution_m");
  s.truncation_cells = r.f64("truncation_cells");
  s.insertions_per_submap = r.size("insertions_per_submap");

  s.local.active_submaps.resize(r.count("local.active_submaps", 8));
  for (std::size_t& a : s.local.active_submaps) a = r.size("local.active_submaps");
  s.local.last_odometry = read_optional_pose(r, "local.last_odometry");
  s.local.last_T_local_sensor = read_pose(r, "local.last_T_local_sensor");
  s.local.last_inserted_pose = read_optional_pose(r, "local.last_inserted_pose");
  s.local.last_inserted_stamp = Time::from_ns(r.i64("local.last_inserted_stamp"));
  s.local.scans = r.size("local.scans");
  s.local.matched_scans = r.size("local.matched_scans");

  s.submaps.resize(r.count("submaps", 24 + 8 + 32 + 16));
  for (SubmapState2d& m : s.submaps) {
    m.T_local_submap = read_pose(r, "submap.T_local_submap");
    m.insertions = r.size("submap.insertions");
    m.fine_bounds = read_box(r, "submap.fine_bounds");
    m.coarse_bounds = read_box(r, "submap.coarse_bounds");
    m.fine_blocks = read_blocks(r, "submap.fine_blocks");
    m.coarse_blocks = read_blocks(r, "submap.coarse_blocks");
  }

  s.scans.resize(r.count("scans", 8 + 24 * 4 + 16));
  for (Slam2dState::Scan& scan : s.scans) {
    scan.stamp = Time::from_ns(r.i64("scan.stamp"));
    scan.T_local_sensor = read_pose(r, "scan.T_local_sensor");
    scan.odometry = read_pose(r, "scan.odometry");
    scan.node_scan = read_optional_index(r, "scan.node_scan");
    scan.anchor = read_optional_index(r, "scan.anchor");
    scan.T_anchor_scan = read_pose(r, "scan.T_anchor_scan");
  }
  s.node_scans.resize(r.count("node_scans", 16 + 24 + 8));
  for (Slam2dState::NodeScan& n : s.node_scans) {
    n.graph_node = r.size("node_scan.graph_node");
    n.scan = r.size("node_scan.scan");
    n.T_local_sensor = read_pose(r, "node_scan.T_local_sensor");
    n.points.resize(r.count("node_scan.points", 16));
    for (Eigen::Vector2d& p : n.points) {
      p.x() = r.f64("node_scan.points");
      p.y() = r.f64("node_scan.points");
    }
  }
  s.submap_records.resize(r.count("submap_records", 8 + 1 + 8));
  for (Slam2dState::SubmapRecord& m : s.submap_records) {
    m.graph_node = r.size("submap_record.graph_node");
    m.finished = r.boolean("submap_record.finished");
    m.node_scans.resize(r.count("submap_record.node_scans", 8));
    for (std::size_t& n : m.node_scans) n = r.size("submap_record.node_scans");
  }
  s.graph_nodes.resize(r.count("graph_nodes", 1 + 24 + 1));
  for (Slam2dState::GraphNode& n : s.graph_nodes) {
    n.kind = r.boolean("graph_node.kind") ? PoseGraphNodeKind2d::kSubmap : PoseGraphNodeKind2d::kScan;
    for (int k = 0; k < 3; ++k) n.x_y_theta[k] = r.f64("graph_node.pose");
    n.fixed = r.boolean("graph_node.fixed");
  }
  s.constraints.resize(r.count("constraints", 16 + 24 + 72 + 1));
  for (PoseGraphConstraint2d& c : s.constraints) {
    c.from_node = r.size("constraint.from_node");
    c.to_node = r.size("constraint.to_node");
    c.T_from_to = read_pose(r, "constraint.T_from_to");
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c.information(i, j) = r.f64("constraint.information");
    }
    const std::uint8_t kind = r.u8("constraint.kind");
    if (kind > static_cast<std::uint8_t>(PoseGraphConstraintKind2d::kLoopClosure)) r.fail("bad value", "constraint.kind");
    c.kind = static_cast<PoseGraphConstraintKind2d>(kind);
  }
  s.pending_matches.resize(r.count("pending_matches", 16 + 24));
  for (Slam2dState::Match& m : s.pending_matches) {
    m.submap = r.size("pending_match.submap");
    m.node_scan = r.size("pending_match.node_scan");
    m.T_submap_sensor = read_pose(r, "pending_match.T_submap_sensor");
  }
  s.T_global_local = read_pose(r, "T_global_local");
  s.newest_closure_node.resize(r.count("newest_closure_node", 8));
  for (std::optional<std::size_t>& n : s.newest_closure_node) n = read_optional_index(r, "newest_closure_node");
  s.pending_closures = r.size("pending_closures");
  s.nodes_at_last_optimization = r.size("nodes_at_last_optimization");
  s.finished_submaps = r.size("finished_submaps");
  s.loop_closures = r.size("loop_closures");
  s.optimizations = r.size("optimizations");
  s.search_jobs = r.size("search_jobs");
  s.connected_search_jobs = r.size("connected_search_jobs");
  if (r.ok() && !r.at_end()) r.fail("trailing bytes after the payload", "end");
  return s;
}

}  // namespace

std::vector<TsdfBlockState2d> export_tsdf_blocks(const TsdfGrid2d& grid) {
  std::vector<TsdfBlockState2d> blocks;
  blocks.reserve(grid.block_count());
  grid.for_each_block([&](const Eigen::Vector2i& index, const TsdfCell2d* cells) {
    TsdfBlockState2d b;
    b.index = index;
    std::copy(cells, cells + kCellsPerBlock, b.cells.begin());
    blocks.push_back(b);
  });
  std::sort(blocks.begin(), blocks.end(), [](const TsdfBlockState2d& a, const TsdfBlockState2d& b) {
    return std::tie(a.index.x(), a.index.y()) < std::tie(b.index.x(), b.index.y());
  });
  return blocks;
}

void import_tsdf_blocks(const std::vector<TsdfBlockState2d>& blocks, TsdfGrid2d& grid) {
  for (const TsdfBlockState2d& b : blocks) std::copy(b.cells.begin(), b.cells.end(), grid.block_cells(b.index));
}

Result<void> save_slam2d_state(const Slam2dState& state, const std::filesystem::path& path) {
  return state_file::write_state_file(path, kMagic, kSlam2dStateFormatVersion, encode(state));
}

Result<Slam2dState> load_slam2d_state(const std::filesystem::path& path) {
  return state_file::load_state_file(path, kMagic, kSlam2dStateFormatVersion, "cairn 2D SLAM state file", decode);
}

}  // namespace cairn::mapping
