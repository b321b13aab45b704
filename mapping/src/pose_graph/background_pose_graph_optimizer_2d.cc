#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_2d.h"

#include <utility>

namespace cairn::mapping {

BackgroundPoseGraphOptimizer2d::BackgroundPoseGraphOptimizer2d() : worker_([this] { run(); }) {}

BackgroundPoseGraphOptimizer2d::~BackgroundPoseGraphOptimizer2d() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_.reset();
  }
  wake_.notify_all();
  worker_.join();
}

void BackgroundPoseGraphOptimizer2d::request_optimization(const PoseGraph2d& graph) {
  PoseGraph2d snapshot = graph;  // copied outside the lock
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) ++superseded_;
    pending_.emplace(std::move(snapshot));
  }
  wake_.notify_one();
}

std::optional<std::vector<Rigid2d>> BackgroundPoseGraphOptimizer2d::take_result() {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::optional<std::vector<Rigid2d>> out = std::move(result_);
  result_.reset();
  return out;
}

std::optional<PoseGraphSolveSummary2d> BackgroundPoseGraphOptimizer2d::last_summary() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return last_summary_;
}

std::optional<std::string> BackgroundPoseGraphOptimizer2d::last_error() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

bool BackgroundPoseGraphOptimizer2d::busy() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return solving_ || pending_.has_value();
}

void BackgroundPoseGraphOptimizer2d::wait_idle() const {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return !solving_ && !pending_.has_value(); });
}

std::size_t BackgroundPoseGraphOptimizer2d::completed_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return completed_;
}

std::size_t BackgroundPoseGraphOptimizer2d::failed_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

std::size_t BackgroundPoseGraphOptimizer2d::superseded_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return superseded_;
}

void BackgroundPoseGraphOptimizer2d::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
    if (stop_) break;
    PoseGraph2d graph = std::move(*pending_);
    pending_.reset();
    solving_ = true;
    lock.unlock();
    Result<PoseGraphSolveSummary2d> solved = graph.optimize();  // no lock held during the solve
    std::vector<Rigid2d> poses;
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

}  // namespace cairn::mapping
