#pragma once
// The mapping stage's live map with loop closure, kept in the optimised world frame so that the
// published map jumps with the published poses when the pose graph is re-optimised (issue 4).
//
// Every registered sweep goes into a ChunkedPointCloudMap (the map the pose graph can move, also what
// finish() assembles for map.ply) and into the live map at T_world_local * T_local_base, the current
// correction. After an optimisation the caller asks for a re-assembly with the current global estimate
// of every sweep: the live map is rebuilt from the chunks, chunk c at T_world_sweep[anchor of c].
//
// Re-assembly costs about as much as inserting every chunk point once (seconds for a map of ten
// million voxels), so by default it runs on a worker thread on a snapshot of the chunks
// (ChunkedPointCloudMap::snapshot(): the sealed chunks shared, not copied). Meanwhile the old live map
// keeps taking sweeps, and each is also queued (a copy) for the worker, which inserts it into the new
// map at the pose it was given. poll() swaps the new map in once the worker has caught up (assembled
// and every queued sweep inserted) — a pointer swap under a mutex; the worker then frees the old map.
// So the mapping thread's share is a copy of the open chunk at the request and of each sweep during a
// re-assembly. One re-assembly runs at a time: request_reassembly() while one runs does nothing and
// returns false (ask again after the next poll(); the caller keeps the newest optimisation it has
// not shown yet).
//
// Memory: while a re-assembly runs the old and the new live map both exist (the new one reserved at
// the old one's size, so no growth doubling on top), plus the queued sweeps; the old one is freed
// right after the swap.
//
// The worker runs SCHED_OTHER at nice 10 (it is started from the mapping thread, which may be
// SCHED_FIFO), named cairn-livemap.
//
// Not thread-safe: one thread (the mapping thread) calls everything; the worker touches only its
// snapshot, the new map and the sweep queue (under a mutex). The destructor and finish() cancel a
// running re-assembly (it stops within one chunk) and wait for the worker.

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "cairn/core/point_cloud.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/chunked_point_cloud_map.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

struct LiveWorldMapOptions {
  mapping::ChunkedPointCloudMapOptions chunks;  // the chunks' and the live map's voxel filter
  bool background = true;                       // false: request_reassembly() rebuilds before it returns
  std::size_t initial_reserve_voxels = 0;       // preallocated in the first live map
};

struct LiveWorldMapStats {
  std::size_t reassemblies = 0;        // finished and swapped in
  std::size_t failed_reassemblies = 0; // out of memory in the worker (the old live map was kept)
  std::size_t reinserted_sweeps = 0;   // added while a re-assembly ran, inserted by the worker
  double last_reassembly_s = 0.0;      // wall time of the assembly itself (worker or inline)
  double max_reassembly_s = 0.0;
  double total_reassembly_s = 0.0;
  std::size_t last_reassembly_chunks = 0;
  double last_swap_s = 0.0;            // poll()'s swap of a background one (the mapping thread)
  double max_swap_s = 0.0;
  double max_request_s = 0.0;          // request_reassembly() of a background one (snapshot, start)
};

class LiveWorldMap {
 public:
  // Throws std::invalid_argument for invalid chunk or voxel options.
  explicit LiveWorldMap(const LiveWorldMapOptions& options);
  ~LiveWorldMap();
  LiveWorldMap(const LiveWorldMap&) = delete;
  LiveWorldMap& operator=(const LiveWorldMap&) = delete;

  // A registered sweep (cloud in the base frame at T_local_base, motion-compensated): into the chunks as
  // sweep `sweep_index` (the pose graph's index, increasing; nullopt: live map only, so it is gone after
  // the next re-assembly, as from the final map) and into the live map at T_world_local * T_local_base.
  // Returns the live map's counts. After finish(), only the live map.
  mapping::VoxelInsertCounts insert(std::optional<std::size_t> sweep_index, const PointCloud& cloud_in_base,
                                    const Rigid3d& T_local_base, const Rigid3d& T_world_local);

  // Rebuilds the live map from the chunks at T_world_sweep (indexed by sweep index; chunks whose anchor
  // is beyond it are left out). Background: starts the worker and returns true, or returns false while
  // a re-assembly still runs. Inline: rebuilds now and returns true. After finish(): false.
  bool request_reassembly(std::vector<Rigid3d> T_world_sweep);
  bool reassembling() const { return reassembling_; }
  // Swaps in a finished background re-assembly (see the contract at the top); true if it did. Never
  // waits for the worker beyond a short mutex hold.
  bool poll();

  // The final map: cancels a running re-assembly, assembles the chunks at T_world_sweep on this thread
  // (ChunkedPointCloudMap::assemble, sweeps without chunks left out), makes that the live map and
  // releases the chunks.
  void finish(const std::vector<Rigid3d>& T_world_sweep);

  const mapping::VoxelPointCloudAccumulator& map() const { return live_; }
  const LiveWorldMapStats& stats() const { return stats_; }
  std::size_t chunk_memory_bytes() const { return chunks_ ? chunks_->memory_bytes() : 0; }

 private:
  struct Build;
  struct PendingSweep {
    PointCloud cloud_in_base;
    Rigid3d T_world_base;
  };
  void cancel_build();
  void record_time(double seconds, std::size_t chunks);

  LiveWorldMapOptions options_;
  std::unique_ptr<mapping::ChunkedPointCloudMap> chunks_;  // null after finish()
  mapping::VoxelPointCloudAccumulator live_;
  std::unique_ptr<Build> build_;  // the running background re-assembly (or the last one, freeing the old map)
  std::unique_ptr<Build> retiring_;  // the one before build_, joined at the next request
  bool reassembling_ = false;     // build_ runs and was not taken by poll()
  LiveWorldMapStats stats_;
};

}  // namespace cairn::daemon
