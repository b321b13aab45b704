#pragma once
// The whole state of a GlobalSlam3d as plain data, and its file form (GlobalSlam3d::export_state() /
// GlobalSlam3d::from_state(), GlobalSlam3d::save() / GlobalSlam3d::load()).
//
// File contract (format version 2; version 1 files, which never hold map state 3, are read too; all integers and floats little-endian, floats IEEE 754):
//   header  : magic "CAIRNS3D" (8 bytes), u32 format version, u64 payload size, u32 CRC-32 (IEEE,
//             cairn/core/crc32.h) of the payload
//   payload : the map geometry (i32 matcher map level the stored levels start at; per stored level f64
//             voxel size and f64 truncation distance), the counts of sweeps, submaps and graph nodes
//             (so every index can be checked where it is read), the sweeps (i64 time ns, T_local_base,
//             graph node, submaps inserted into, matching points as f32 x y z), the submaps
//             (T_local_submap, graph node, sweeps, u8 map state 0 active / 1 stored / 2 unusable /
//             3 active with its map and, for 1 and 3, per level the TSDF blocks of 8 x 8 x 8 voxels {f32 sdf, f32 weight} with
//             their i32 block index, sorted by (x, y, z)), the pose graph (node kind, pose, fixed flag;
//             constraints with from, to, T_from_to, the full 6 x 6 information and the kind), the
//             searched (sweep, submap) pairs, T_world_local and the counters. A pose is f64 x y z and
//             the unit quaternion as f64 x y z w. Sizes and indices are u64.
//   The payload ends exactly at the header's size (trailing bytes are an error).
// The searched levels are stored: what GlobalSlam3d keeps of a finished submap, and of an active
// (unfinished) one its levels as of saving (state 3; state 0 when they could not be copied), so that a
// localisation in the map can use the place the mapping run ended in. Saving writes FILE.tmp and renames it over FILE (atomic on POSIX
// file systems). Loading never throws on file content: a short, corrupted (CRC), wrong-magic or
// wrong-version file, or one whose indices do not fit together (an index beyond its count, a sweep
// pointing at a submap node, stored levels that differ from the geometry, a non-symmetric or
// non-finite information matrix), gives an Error naming the file, the field and its byte offset.
// Functions are thread-safe (no shared state).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/pose_graph/pose_graph_3d.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"

namespace cairn::mapping {

inline constexpr std::uint32_t kGlobalSlam3dStateFormatVersion = 2;

struct TsdfBlockState3d {
  Eigen::Vector3i index = Eigen::Vector3i::Zero();  // block coordinate (voxel index / 8, floored)
  std::array<TsdfVoxel, TsdfGrid3d::kBlockVoxels> voxels{};  // TsdfGrid3d's order: x fastest, then y, z
  bool operator==(const TsdfBlockState3d& o) const;
};

struct TsdfLevelGeometry3d {
  double resolution_m = 0.0;
  double truncation_distance_m = 0.0;
  bool operator==(const TsdfLevelGeometry3d&) const = default;
};

enum class SubmapMapState3d : std::uint8_t {
  kActive = 0,        // unfinished when saved, without a map: never searched after loading
  kStored = 1,        // finished: its searched levels are in `levels`
  kUnusable = 2,      // finished, but the searched levels could not be kept (options did not fit it)
  kActiveStored = 3,  // unfinished when saved, its searched levels as of saving in `levels`: searched in
                      // localisation; mapping continues it (when the producer passes it again) as kActive
};
// kStored and kActiveStored carry `levels`.
constexpr bool has_stored_levels(SubmapMapState3d s) {
  return s == SubmapMapState3d::kStored || s == SubmapMapState3d::kActiveStored;
}

struct GlobalSlam3dState {
  // Map geometry of the stored levels: level 0 of a stored submap is level `map_level` of the
  // submaps the odometry built; one entry per stored level.
  int map_level = 0;
  std::vector<TsdfLevelGeometry3d> levels;

  struct Sweep {
    Time time;
    Rigid3d T_local_base;
    std::size_t graph_node = 0;
    std::vector<std::size_t> submaps;             // inserted into (indices into `submaps`)
    std::vector<Eigen::Vector3f> matching_points;  // filtered cloud in the base frame; empty: never searched
  };
  std::vector<Sweep> sweeps;  // input order
  struct Submap {
    Rigid3d T_local_submap;
    std::size_t graph_node = 0;
    std::vector<std::size_t> sweeps;  // inserted into it (indices into `sweeps`)
    SubmapMapState3d map_state = SubmapMapState3d::kActive;
    std::vector<std::vector<TsdfBlockState3d>> levels;  // kStored, kActiveStored: one per geometry level, blocks sorted
  };
  std::vector<Submap> submaps;  // first-seen order
  struct Node {
    PoseGraphNodeKind3d kind = PoseGraphNodeKind3d::kScan;
    Rigid3d pose;  // T_world_node
    bool fixed = false;
  };
  std::vector<Node> nodes;
  std::vector<PoseGraphConstraint3d> constraints;
  std::vector<std::pair<std::size_t, std::size_t>> searched;  // (sweep, submap) pairs already matched, sorted
  Rigid3d T_world_local;

  // Counters (GlobalSlam3dStatistics continues from them).
  std::size_t sweeps_since_solve = 0;
  std::size_t pending_closures = 0;
  std::size_t loop_closures = 0;
  std::size_t finished_submaps = 0;
  std::size_t searches = 0;
  std::size_t rejected = 0;
  std::size_t failed_searches = 0;
  std::size_t dropped_searches = 0;
  std::size_t optimizations = 0;
  std::size_t failed_optimizations = 0;
};

// Writes `state` to `path` atomically (path + ".tmp", then rename). Error names the file on I/O failure.
Result<void> save_global_slam_3d_state(const std::filesystem::path& path, const GlobalSlam3dState& state);
// Reads a file written by save_global_slam_3d_state (format and index checks above).
Result<GlobalSlam3dState> load_global_slam_3d_state(const std::filesystem::path& path);

// A TSDF grid as blocks sorted by (x, y, z) block index, and back (into an empty grid of the right
// geometry); shared by GlobalSlam3d and tests.
std::vector<TsdfBlockState3d> export_tsdf_blocks_3d(const TsdfGrid3d& grid);
void import_tsdf_blocks_3d(const std::vector<TsdfBlockState3d>& blocks, TsdfGrid3d& grid);
// The stored levels of a submap as a map (level 0 = the first stored level). Throws
// std::invalid_argument if the geometry is empty, not positive or the level counts differ.
MultiResolutionTsdf3d tsdf_from_levels_3d(const std::vector<TsdfLevelGeometry3d>& geometry,
                                          const std::vector<std::vector<TsdfBlockState3d>>& levels);

}  // namespace cairn::mapping
