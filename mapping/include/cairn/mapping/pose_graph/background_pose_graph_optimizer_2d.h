#pragma once
// Runs PoseGraph2d::optimize() on a thread of its own so the mapping loop never waits for a solve.
// request_optimization() copies the caller's graph (a snapshot: the caller keeps adding nodes and
// constraints to its own graph) and hands it to the worker; if a snapshot is still waiting because
// a solve is running, the newer snapshot replaces it (counted as superseded). take_result() returns
// the optimised poses of every node of the last finished snapshot, once; nodes the caller added
// after that snapshot are not in it (re-seed them, e.g. with the correction of the last node).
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
#include <vector>

#include "cairn/core/transform.h"
#include "cairn/mapping/pose_graph/pose_graph_2d.h"

namespace cairn::mapping {

class BackgroundPoseGraphOptimizer2d {
 public:
  BackgroundPoseGraphOptimizer2d();
  ~BackgroundPoseGraphOptimizer2d();
  BackgroundPoseGraphOptimizer2d(const BackgroundPoseGraphOptimizer2d&) = delete;
  BackgroundPoseGraphOptimizer2d& operator=(const BackgroundPoseGraphOptimizer2d&) = delete;

  // Copies `graph` and wakes the worker. Returns at once (the cost is the copy).
  void request_optimization(const PoseGraph2d& graph);
  // Poses of all nodes of the most recent finished snapshot (index = node id), or nullopt if no solve
  // finished since the last call. A failed solve yields no result (see last_error()).
  std::optional<std::vector<Rigid2d>> take_result();
  // Summary of the most recent successful solve.
  std::optional<PoseGraphSolveSummary2d> last_summary() const;
  // Message of the most recent failed solve, if any.
  std::optional<std::string> last_error() const;

  // True while a snapshot is waiting or being solved.
  bool busy() const;
  // Blocks until no snapshot is waiting or being solved (for tests and lockstep runs).
  void wait_idle() const;

  std::size_t completed_count() const;   // successful solves
  std::size_t failed_count() const;      // solves that returned an error
  std::size_t superseded_count() const;  // snapshots replaced before their solve started

 private:
  void run();

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;  // worker: a snapshot arrived or stop
  mutable std::condition_variable idle_;  // waiters: the worker became idle
  std::optional<PoseGraph2d> pending_;
  bool solving_ = false;
  bool stop_ = false;
  std::optional<std::vector<Rigid2d>> result_;
  std::optional<PoseGraphSolveSummary2d> last_summary_;
  std::optional<std::string> last_error_;
  std::size_t completed_ = 0;
  std::size_t failed_ = 0;
  std::size_t superseded_ = 0;
  std::thread worker_;  // last: starts after every other member is constructed
};

}  // namespace cairn::mapping
