#pragma once
// Runs Graph::optimize() on a thread of its own so the mapping loop never waits for a solve.
// request_optimization() copies the caller's graph (a snapshot: the caller keeps adding nodes and
// constraints to its own graph) and hands it to the worker; if a snapshot is still waiting because
// a solve is running, the newer snapshot replaces it (counted as superseded). take_result() returns
// the optimised poses of every node of the last finished snapshot, once; nodes the caller added
// after that snapshot are not in it (re-seed them, e.g. with the correction of the last node).
//
// Graph is a copyable pose graph (PoseGraph2d, PoseGraph3d) with
//     Result<Summary> optimize();   std::vector<Pose> poses() const;
// Pose and Summary are deduced from those two members.
//
// Thread-safe: every member may be called from any thread. The mutex guards only the hand-over of
// snapshots and results, never the solve. The destructor lets a running solve finish, drops a
// waiting snapshot and joins the thread.

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace cairn::mapping {

template <typename Graph>
class BackgroundPoseGraphOptimizer {
 public:
  using Pose = typename decltype(std::declval<const Graph&>().poses())::value_type;
  using Summary = std::remove_cvref_t<decltype(std::declval<Graph&>().optimize().value())>;

  BackgroundPoseGraphOptimizer() : worker_([this] { run(); }) {}
  ~BackgroundPoseGraphOptimizer() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      pending_.reset();
    }
    wake_.notify_all();
    worker_.join();
  }
  BackgroundPoseGraphOptimizer(const BackgroundPoseGraphOptimizer&) = delete;
  BackgroundPoseGraphOptimizer& operator=(const BackgroundPoseGraphOptimizer&) = delete;

  // Copies `graph` and wakes the worker. Returns at once (the cost is the copy).
  void request_optimization(const Graph& graph) {
    Graph snapshot = graph;  // copied outside the lock
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (pending_) ++superseded_;
      pending_.emplace(std::move(snapshot));
    }
    wake_.notify_one();
  }

  // Poses of all nodes of the most recent finished snapshot (index = node id), or nullopt if no solve
  // finished since the last call. A failed solve yields no result (see last_error()).
  std::optional<std::vector<Pose>> take_result() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::optional<std::vector<Pose>> out = std::move(result_);
    result_.reset();
    return out;
  }
  // Summary of the most recent successful solve.
  std::optional<Summary> last_summary() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_summary_;
  }
  // Message of the most recent failed solve, if any.
  std::optional<std::string> last_error() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_error_;
  }

  // True while a snapshot is waiting or being solved.
  bool busy() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return solving_ || pending_.has_value();
  }
  // Blocks until no snapshot is waiting or being solved (for tests and lockstep runs).
  void wait_idle() const {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [this] { return !solving_ && !pending_.has_value(); });
  }

  std::size_t completed_count() const { return locked_read(completed_); }    // successful solves
  std::size_t failed_count() const { return locked_read(failed_); }          // solves that returned an error
  std::size_t superseded_count() const { return locked_read(superseded_); }  // snapshots replaced before their solve started

 private:
  std::size_t locked_read(const std::size_t& counter) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return counter;
  }

  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
      if (stop_) break;
      Graph graph = std::move(*pending_);
      pending_.reset();
      solving_ = true;
      lock.unlock();
      auto solved = graph.optimize();  // no lock held during the solve
      std::vector<Pose> poses;
      if (solved.ok()) poses = graph.poses();
      lock.lock();
      solving_ = false;
      if (solved.ok()) {
        result_ = std::move(poses);
        last_summary_ = solved.value();
        ++completed_;
      } else {
        last_error_ = solved.error().message;
        ++failed_;
      }
      if (!pending_) idle_.notify_all();
    }
    solving_ = false;
    idle_.notify_all();
  }

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;  // worker: a snapshot arrived or stop
  mutable std::condition_variable idle_;  // waiters: the worker became idle
  std::optional<Graph> pending_;
  bool solving_ = false;
  bool stop_ = false;
  std::optional<std::vector<Pose>> result_;
  std::optional<Summary> last_summary_;
  std::optional<std::string> last_error_;
  std::size_t completed_ = 0;
  std::size_t failed_ = 0;
  std::size_t superseded_ = 0;
  std::thread worker_;  // last: starts after every other member is constructed
};

}  // namespace cairn::mapping
