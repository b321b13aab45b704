#include "cairn/mapping/constraint_search/constraint_search_pool.h"

#include <stdexcept>
#include <utility>

namespace cairn::mapping {

ConstraintSearchPool::ConstraintSearchPool(const ConstraintSearchPoolOptions& options)
    : num_threads_(options.num_threads < 1 ? 0 : static_cast<std::size_t>(options.num_threads)),
      max_queued_jobs_(options.max_queued_jobs) {
  if (options.num_threads < 1 || options.max_queued_jobs < 1) {
    throw std::invalid_argument("ConstraintSearchPool: need num_threads >= 1 and max_queued_jobs >= 1");
  }
  workers_.reserve(num_threads_);
  for (std::size_t i = 0; i < num_threads_; ++i) workers_.emplace_back([this] { run(); });
}

ConstraintSearchPool::~ConstraintSearchPool() { shutdown(); }

bool ConstraintSearchPool::submit(std::function<void()> job) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (stop_ || !job || queue_.size() >= max_queued_jobs_) {
      ++rejected_;
      return false;
    }
    queue_.push_back(std::move(job));
  }
  work_.notify_one();
  return true;
}

void ConstraintSearchPool::wait_idle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return queue_.empty() && running_ == 0; });
}

void ConstraintSearchPool::shutdown() {
  std::vector<std::thread> workers;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    workers.swap(workers_);  // a second caller finds nothing left to join
  }
  work_.notify_all();
  for (std::thread& t : workers) t.join();
}

std::size_t ConstraintSearchPool::queued_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::size_t ConstraintSearchPool::completed_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return completed_;
}

std::size_t ConstraintSearchPool::rejected_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return rejected_;
}

std::size_t ConstraintSearchPool::failed_count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

void ConstraintSearchPool::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    work_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) break;  // stop requested and nothing left to run
    std::function<void()> job = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    bool threw = false;
    try {
      job();
    } catch (...) {
      threw = true;
    }
    lock.lock();
    --running_;
    ++completed_;
    if (threw) ++failed_;
    if (queue_.empty() && running_ == 0) idle_.notify_all();
  }
}

}  // namespace cairn::mapping
