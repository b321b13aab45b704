#pragma once
// The whole state of a Slam2d run as plain data, and its file form (Slam2d::export_state() /
// Slam2d::from_state(), Slam2d::save() / Slam2d::load()).
//
// File contract (format version 1, all integers and floats little-endian, floats IEEE 754):
//   header  : magic "CAIRNS2D" (8 bytes), u32 format version, u64 payload size, u32 CRC-32 (IEEE,
//             cairn/core/crc32.h) of the payload
//   payload : map geometry (f64 fine and coarse resolution, f64 truncation cells, u64 insertions per
//             submap: a loaded map must match the options it is loaded with), then the local SLAM
//             state, the submaps (pose, insertion count, cell bounds, both TSDF grids as blocks of
//             16 x 16 cells {f32 sdf, f32 weight}, sorted by block index), the scans (i64 stamp ns,
//             poses), the scan nodes (with their filtered points), the submap records, the pose
//             graph (node kind, raw x y theta, fixed flag; constraints with kind and the full 3 x 3
//             information matrix), the pending matches and the counters. Poses are f64 x, y, theta.
//   The payload ends exactly at the header's size (trailing bytes are an error).
// Saving writes FILE.tmp and renames it over FILE (atomic on POSIX file systems). Loading never
// throws on file content: a short, corrupted (CRC), wrong-magic or wrong-version file, or one whose
// indices do not fit together, gives an Error naming the file, the field and its byte offset.
// Functions are thread-safe (no shared state).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/pose_graph/pose_graph_2d.h"
#include "cairn/mapping/slam2d/local_slam_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

namespace cairn::mapping {

inline constexpr std::uint32_t kSlam2dStateFormatVersion = 1;

struct TsdfBlockState2d {
  Eigen::Vector2i index = Eigen::Vector2i::Zero();  // block index (cell / 16, floored)
  std::array<TsdfCell2d, TsdfGrid2d::kBlockEdgeCells * TsdfGrid2d::kBlockEdgeCells> cells{};
};

struct SubmapState2d {
  Rigid2d T_local_submap;
  std::size_t insertions = 0;
  Eigen::AlignedBox2i fine_bounds;
  Eigen::AlignedBox2i coarse_bounds;
  std::vector<TsdfBlockState2d> fine_blocks;  // sorted by (x, y) block index
  std::vector<TsdfBlockState2d> coarse_blocks;
};

struct Slam2dState {
  // Map geometry the submaps were built with.
  double fine_resolution_m = 0.0;
  double coarse_resolution_m = 0.0;
  double truncation_cells = 0.0;
  std::size_t insertions_per_submap = 0;

  LocalSlam2dState local;
  std::vector<SubmapState2d> submaps;  // every submap of the local SLAM, creation order

  struct Scan {
    Time stamp;
    Rigid2d T_local_sensor;
    Rigid2d odometry;
    std::optional<std::size_t> node_scan;
    std::optional<std::size_t> anchor;
    Rigid2d T_anchor_scan;
  };
  std::vector<Scan> scans;
  struct NodeScan {
    std::size_t graph_node = 0;
    std::size_t scan = 0;
    std::vector<Eigen::Vector2d> points;
    Rigid2d T_local_sensor;
  };
  std::vector<NodeScan> node_scans;
  struct SubmapRecord {
    std::size_t graph_node = 0;
    std::vector<std::size_t> node_scans;
    bool finished = false;
  };
  std::vector<SubmapRecord> submap_records;  // submaps that entered the graph (a prefix of `submaps`)
  struct GraphNode {
    PoseGraphNodeKind2d kind = PoseGraphNodeKind2d::kScan;
    Eigen::Vector3d x_y_theta = Eigen::Vector3d::Zero();
    bool fixed = false;
  };
  std::vector<GraphNode> graph_nodes;
  std::vector<PoseGraphConstraint2d> constraints;
  struct Match {
    std::size_t submap = 0;
    std::size_t node_scan = 0;
    Rigid2d T_submap_sensor;
  };
  std::vector<Match> pending_matches;  // searched but not yet in the graph
  Rigid2d T_global_local;
  std::vector<std::optional<std::size_t>> newest_closure_node;
  std::size_t pending_closures = 0;
  std::size_t nodes_at_last_optimization = 0;
  std::size_t finished_submaps = 0;
  std::size_t loop_closures = 0;
  std::size_t optimizations = 0;
  std::size_t search_jobs = 0;
  std::size_t connected_search_jobs = 0;
};

// Writes `state` to `path` atomically (path + ".tmp", then rename). Error names the file on I/O failure.
Result<void> save_slam2d_state(const Slam2dState& state, const std::filesystem::path& path);
// Reads a file written by save_slam2d_state (format checks above; index consistency is checked by
// Slam2d::from_state).
Result<Slam2dState> load_slam2d_state(const std::filesystem::path& path);

// Grid <-> blocks (sorted), shared by Slam2d and tests.
std::vector<TsdfBlockState2d> export_tsdf_blocks(const TsdfGrid2d& grid);
void import_tsdf_blocks(const std::vector<TsdfBlockState2d>& blocks, TsdfGrid2d& grid);

}  // namespace cairn::mapping
