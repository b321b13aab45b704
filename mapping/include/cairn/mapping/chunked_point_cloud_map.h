#pragma once
// A point-cloud map that the pose graph can still move (thesis 5.6: loop closure corrects the past
// trajectory, so a map accumulated in the odometry frame would keep the drift). Consecutive sweeps are
// grouped into chunks; each chunk is voxel-filtered in the frame of its first sweep (its anchor), using
// the odometry's relative poses, which are locally consistent. assemble() merges the chunks placed by
// whatever pose the caller now holds for each anchor sweep, e.g. the optimised pose-graph node.
//
// Memory: a chunk's voxel map is sealed into a compact cloud (one point per voxel, no hash table) when
// the next chunk starts, so only the open chunk carries an accumulator.
//
// Snapshot: snapshot() takes the chunks as they are now — the sealed ones shared (they never change
// again), the open one copied (at most one chunk's voxels) — so another thread can assemble them while
// this map keeps growing (the live map in the optimised frame, daemon/live_world_map.h).
//
// Frames: "local" is the frame of the poses given to insert(); the cloud of insert() is in the base
// frame at T_local_base (motion-compensated). Not thread-safe: one writer, const access while nobody
// inserts. A Snapshot is immutable and may be used on any thread, however the map changes meanwhile.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "cairn/core/point_cloud.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::mapping {

struct ChunkedPointCloudMapOptions {
  VoxelAccumulatorOptions voxels;    // filter of each chunk (ranges apply to the base-frame cloud) and of
                                     // the assembled map (its voxel size and max_points; no range filter)
  std::size_t sweeps_per_chunk = 10; // >= 1
};

// The function that places a chunk: T_world_anchor(anchor sweep index), nullopt leaves the chunk out.
using ChunkPlacement = std::function<std::optional<Rigid3d>(std::size_t anchor_sweep_index)>;

class ChunkedPointCloudMap {
 public:
  class Snapshot;

  // Throws std::invalid_argument for sweeps_per_chunk == 0 or invalid voxel options.
  explicit ChunkedPointCloudMap(const ChunkedPointCloudMapOptions& options);

  // Adds sweep number `sweep_index` (the caller's index, increasing; it names the anchor later).
  void insert(std::size_t sweep_index, const PointCloud& cloud_in_base, const Rigid3d& T_local_base);

  // The merged map: chunk c placed by T_world_anchor(anchor sweep index of c). Chunks for which the
  // function returns nullopt are left out. `reserve_voxels` > 0 preallocates the result (e.g. the size
  // of the previous assembly: no array growth, which briefly holds the records twice).
  VoxelPointCloudAccumulator assemble(const ChunkPlacement& T_world_anchor, std::size_t reserve_voxels = 0) const;

  // The chunks as they are now, for assembly on another thread (see the contract at the top).
  Snapshot snapshot() const;

  std::size_t chunk_count() const { return chunks_.size(); }
  std::size_t point_count() const;   // points held by all chunks (sealed and open)
  std::size_t memory_bytes() const;  // approximately

 private:
  struct Chunk {
    std::size_t anchor_sweep_index = 0;
    Rigid3d T_anchor_local;
    std::size_t sweeps = 0;
    std::unique_ptr<VoxelPointCloudAccumulator> open;  // null once sealed
    std::shared_ptr<const PointCloud> sealed;          // anchor frame, one point per voxel (shared by snapshots)
  };
  void seal(Chunk& chunk) const;

  ChunkedPointCloudMapOptions options_;
  std::vector<Chunk> chunks_;
};

class ChunkedPointCloudMap::Snapshot {
 public:
  // Same as ChunkedPointCloudMap::assemble() on the chunks at the time of the snapshot.
  VoxelPointCloudAccumulator assemble(const ChunkPlacement& T_world_anchor, std::size_t reserve_voxels = 0) const;
  std::size_t chunk_count() const { return chunks_.size(); }

 private:
  friend class ChunkedPointCloudMap;
  struct Chunk {
    std::size_t anchor_sweep_index = 0;
    std::shared_ptr<const PointCloud> points;  // anchor frame, one point per voxel
  };
  VoxelAccumulatorOptions voxels_;
  std::vector<Chunk> chunks_;
};

}  // namespace cairn::mapping
