#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>

#include "cairn/mapping/constraint_search/constraint_search_pool.h"

namespace cairn::mapping {
namespace {

TEST(ConstraintSearchPool, RunsEveryAcceptedJobBeforeWaitIdleReturns) {
  ConstraintSearchPool pool({3, 1000});
  std::atomic<int> sum{0};
  for (int i = 1; i <= 200; ++i) ASSERT_TRUE(pool.submit([&sum, i] { sum += i; }));
  pool.wait_idle();
  EXPECT_EQ(sum.load(), 200 * 201 / 2);
  EXPECT_EQ(pool.completed_count(), 200u);
  EXPECT_EQ(pool.rejected_count(), 0u);
  EXPECT_EQ(pool.num_threads(), 3u);
}

TEST(ConstraintSearchPool, RejectsAndCountsJobsWhenTheQueueIsFull) {
  ConstraintSearchPool pool({1, 2});
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  ASSERT_TRUE(pool.submit([released, &started] {
    started.set_value();
    released.wait();
  }));
  started.get_future().wait();  // the only worker is busy; the queue is empty
  EXPECT_TRUE(pool.submit([] {}));
  EXPECT_TRUE(pool.submit([] {}));
  EXPECT_FALSE(pool.submit([] {}));
  EXPECT_EQ(pool.queued_count(), 2u);
  EXPECT_EQ(pool.rejected_count(), 1u);
  release.set_value();
  pool.wait_idle();
  EXPECT_EQ(pool.completed_count(), 3u);
}

TEST(ConstraintSearchPool, AThrowingJobIsCountedAndTheWorkerSurvives) {
  ConstraintSearchPool pool({1, 8});
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.submit([] { throw std::runtime_error("boom"); }));
  ASSERT_TRUE(pool.submit([&ran] { ++ran; }));
  pool.wait_idle();
  EXPECT_EQ(ran.load(), 1);
  EXPECT_EQ(pool.failed_count(), 1u);
  EXPECT_EQ(pool.completed_count(), 2u);
}

TEST(ConstraintSearchPool, ShutdownRunsQueuedJobsAndThenRejects) {
  std::atomic<int> ran{0};
  ConstraintSearchPool pool({2, 64});
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(pool.submit([&ran] {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      ++ran;
    }));
  }
  pool.shutdown();
  EXPECT_EQ(ran.load(), 20);
  EXPECT_FALSE(pool.submit([] {}));
  pool.shutdown();  // idempotent
}

TEST(ConstraintSearchPool, RejectsBadOptions) {
  EXPECT_THROW(ConstraintSearchPool({0, 4}), std::invalid_argument);
  EXPECT_THROW(ConstraintSearchPool({2, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
