#include "cairn/daemon/live_world_map.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <new>
#include <stdexcept>
#include <thread>
#include <utility>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "cairn/daemon/realtime.h"

namespace cairn::daemon {
namespace {

// The worker is started from the mapping thread, which may run SCHED_FIFO: a multi-second rebuild must
// not inherit that, and under load it yields to the measurement, mapping and search threads (nice 10;
// on Linux the nice value is per thread). Best effort: failures leave it as it is.
void lower_worker_priority() {
  set_thread_name("cairn-livemap");
  sched_param normal{};
  normal.sched_priority = 0;
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Chunk placement by sweep index; anchors beyond the poses (or any, once cancelled) are left out.
mapping::ChunkPlacement placement(const std::vector<Rigid3d>& T_world_sweep, const std::atomic<bool>* cancel) {
  return [&T_world_sweep, cancel](std::size_t anchor) -> std::optional<Rigid3d> {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) return std::nullopt;
    if (anchor >= T_world_sweep.size()) return std::nullopt;
    return T_world_sweep[anchor];
  };
}

}  // namespace

// One background re-assembly. The worker assembles the snapshot, then inserts the sweeps the mapping
// thread queues meanwhile, and waits (`caught_up`) until poll() takes the result — handing it the old live
// map, which the worker frees before it exits — or more sweeps come, or it is cancelled.
struct LiveWorldMap::Build {
  mapping::ChunkedPointCloudMap::Snapshot snapshot;
  std::vector<Rigid3d> T_world_sweep;
  std::size_t reserve_voxels = 0;
  std::atomic<bool> cancel{false};
  std::thread worker;

  std::mutex mutex;  // guards everything below
  std::condition_variable wake;
  std::deque<PendingSweep> queue;  // sweeps added since the snapshot, not yet in `result`
  bool caught_up = false;          // assembled, every queued sweep inserted, waiting
  bool taken = false;              // poll() took the result (or dropped a failed one)
  bool failed = false;             // out of memory: no result
  std::optional<mapping::VoxelPointCloudAccumulator> result;
  std::optional<mapping::VoxelPointCloudAccumulator> retired;  // the old live map, freed by the worker
  double seconds = 0.0;            // the snapshot's assembly
  std::size_t reinserted = 0;

  void run() {
    lower_worker_priority();
    const auto start = std::chrono::steady_clock::now();
    std::optional<mapping::VoxelPointCloudAccumulator> assembled;
    bool out_of_memory = false;
    try {
      assembled.emplace(snapshot.assemble(placement(T_world_sweep, &cancel), reserve_voxels));
    } catch (const std::bad_alloc&) {
      out_of_memory = true;
    } catch (const std::length_error&) {  // reserve() beyond what can be allocated
      out_of_memory = true;
    }
    std::unique_lock<std::mutex> lock(mutex);
    seconds = seconds_since(start);
    failed = out_of_memory;
    result = std::move(assembled);
    while (!taken && !cancel.load(std::memory_order_relaxed)) {
      if (queue.empty()) {
        caught_up = true;
        wake.wait(lock, [this] { return taken || cancel.load(std::memory_order_relaxed) || !queue.empty(); });
        caught_up = false;
        continue;
      }
      const PendingSweep sweep = std::move(queue.front());
      queue.pop_front();
      lock.unlock();  // the mapping thread may queue the next sweep meanwhile; poll() waits for caught_up
      try {
        if (result) result->insert(sweep.cloud_in_base, sweep.T_world_base);
      } catch (const std::bad_alloc&) {
        result.reset();  // safe unlocked: poll() reads `result` only once caught_up
        out_of_memory = true;
      }
      lock.lock();
      if (out_of_memory) failed = true;
      ++reinserted;
    }
    std::optional<mapping::VoxelPointCloudAccumulator> old = std::move(retired);
    lock.unlock();
    old.reset();  // freeing a large map takes tens of milliseconds: not on the mapping thread
  }
};

LiveWorldMap::LiveWorldMap(const LiveWorldMapOptions& options)
    : options_(options),
      chunks_(std::make_unique<mapping::ChunkedPointCloudMap>(options.chunks)),
      live_(options.chunks.voxels) {
  if (options.initial_reserve_voxels > 0) live_.reserve(options.initial_reserve_voxels);
}

LiveWorldMap::~LiveWorldMap() { cancel_build(); }

mapping::VoxelInsertCounts LiveWorldMap::insert(std::optional<std::size_t> sweep_index, const PointCloud& cloud_in_base,
                                                const Rigid3d& T_local_base, const Rigid3d& T_world_local) {
  if (chunks_ && sweep_index) chunks_->insert(*sweep_index, cloud_in_base, T_local_base);
  const Rigid3d T_world_base = T_world_local * T_local_base;
  if (reassembling()) {  // not in the snapshot being assembled: the worker adds it to the new map
    PendingSweep copy{cloud_in_base, T_world_base};
    const std::lock_guard<std::mutex> lock(build_->mutex);
    build_->queue.push_back(std::move(copy));
    build_->wake.notify_one();
  }
  return live_.insert(cloud_in_base, T_world_base);
}

bool LiveWorldMap::request_reassembly(std::vector<Rigid3d> T_world_sweep) {
  if (!chunks_ || reassembling()) return false;
  if (build_) {  // the previous worker may still be freeing the old map: join it at the next request
    if (retiring_) retiring_->worker.join();  // long done: a whole re-assembly ago
    retiring_ = std::move(build_);
  }
  if (!options_.background) {
    const auto start = std::chrono::steady_clock::now();
    mapping::VoxelPointCloudAccumulator rebuilt = chunks_->assemble(placement(T_world_sweep, nullptr), live_.size());
    live_ = std::move(rebuilt);
    record_time(seconds_since(start), chunks_->chunk_count());
    return true;
  }
  const auto start = std::chrono::steady_clock::now();
  auto build = std::make_unique<Build>();
  build->snapshot = chunks_->snapshot();
  build->T_world_sweep = std::move(T_world_sweep);
  build->reserve_voxels = live_.size();
  Build* b = build.get();
  b->worker = std::thread([b] { b->run(); });
  build_ = std::move(build);
  reassembling_ = true;
  stats_.max_request_s = std::max(stats_.max_request_s, seconds_since(start));
  return true;
}

bool LiveWorldMap::poll() {
  if (!reassembling()) return false;
  const auto start = std::chrono::steady_clock::now();
  Build& b = *build_;
  const std::lock_guard<std::mutex> lock(b.mutex);
  // caught_up is stale while sweeps queued after the worker went to sleep wait for it to wake.
  if (!b.caught_up || !b.queue.empty()) return false;
  b.taken = true;
  b.wake.notify_one();
  reassembling_ = false;
  if (b.failed || !b.result) {
    ++stats_.failed_reassemblies;
    return false;
  }
  b.retired = std::move(live_);
  live_ = std::move(*b.result);
  stats_.reinserted_sweeps += b.reinserted;
  record_time(b.seconds, b.snapshot.chunk_count());
  stats_.last_swap_s = seconds_since(start);
  stats_.max_swap_s = std::max(stats_.max_swap_s, stats_.last_swap_s);
  return true;
}

void LiveWorldMap::finish(const std::vector<Rigid3d>& T_world_sweep) {
  cancel_build();
  if (!chunks_) return;
  live_ = chunks_->assemble(placement(T_world_sweep, nullptr), live_.size());
  chunks_.reset();
}

void LiveWorldMap::cancel_build() {
  if (retiring_) {
    retiring_->worker.join();
    retiring_.reset();
  }
  if (!build_) return;
  {
    const std::lock_guard<std::mutex> lock(build_->mutex);
    build_->cancel.store(true, std::memory_order_relaxed);
    build_->wake.notify_one();
  }
  build_->worker.join();
  build_.reset();
  reassembling_ = false;
}

void LiveWorldMap::record_time(double seconds, std::size_t chunks) {
  ++stats_.reassemblies;
  stats_.last_reassembly_s = seconds;
  stats_.max_reassembly_s = std::max(stats_.max_reassembly_s, seconds);
  stats_.total_reassembly_s += seconds;
  stats_.last_reassembly_chunks = chunks;
}

}  // namespace cairn::daemon
