#pragma once
// A fixed-size pool of worker threads for constraint searches (thesis 5.6.1: scans are matched
// against finished submaps off the mapping thread). Jobs are plain std::function<void()>; the queue
// is bounded, and a job submitted while it is full is rejected (submit() returns false, counted) so
// the producer never blocks. wait_idle() blocks until every accepted job has run, which gives
// lockstep, reproducible runs when the producer waits after each batch.
//
// Thread-safe. A job that throws is caught and counted (the worker survives). shutdown() (also run
// by the destructor) stops accepting, runs the jobs still queued and joins the workers.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cairn::mapping {

struct ConstraintSearchPoolOptions {
  int num_threads = 2;              // worker threads
  std::size_t max_queued_jobs = 64; // jobs waiting (not running) before submit() rejects
};

class ConstraintSearchPool {
 public:
  // Throws std::invalid_argument for num_threads < 1 or max_queued_jobs < 1.
  explicit ConstraintSearchPool(const ConstraintSearchPoolOptions& options);
  ~ConstraintSearchPool();
  ConstraintSearchPool(const ConstraintSearchPool&) = delete;
  ConstraintSearchPool& operator=(const ConstraintSearchPool&) = delete;

  // False if the queue is full or the pool is shut down (the job is dropped and counted).
  bool submit(std::function<void()> job);
  // Blocks until the queue is empty and no job is running.
  void wait_idle();
  void shutdown();

  std::size_t num_threads() const { return num_threads_; }
  std::size_t queued_count() const;     // waiting now
  std::size_t completed_count() const;  // finished, including the ones that threw
  std::size_t rejected_count() const;   // refused by submit()
  std::size_t failed_count() const;     // threw an exception

 private:
  void run();

  const std::size_t num_threads_;
  const std::size_t max_queued_jobs_;
  mutable std::mutex mutex_;
  std::condition_variable work_;
  std::condition_variable idle_;
  std::deque<std::function<void()>> queue_;
  std::size_t running_ = 0;
  std::size_t completed_ = 0;
  std::size_t rejected_ = 0;
  std::size_t failed_ = 0;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace cairn::mapping
