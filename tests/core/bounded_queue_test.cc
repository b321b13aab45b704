#include "cairn/core/bounded_queue.h"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/packet_pool.h"

namespace cairn {
namespace {

TEST(BoundedQueue, DropsOldestLidarPacketWhenQueueFull) {
  BoundedQueue q("lidar", 4, QueueOverflowPolicy::kDropOldest);
  std::uint32_t evicted = BoundedQueue::kNil;
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_EQ(q.push(i, evicted), BoundedQueue::PushOutcome::kPushed);
  EXPECT_EQ(q.push(4, evicted), BoundedQueue::PushOutcome::kPushedEvictedOldest);
  EXPECT_EQ(evicted, 0u);
  EXPECT_EQ(q.push(5, evicted), BoundedQueue::PushOutcome::kPushedEvictedOldest);
  EXPECT_EQ(evicted, 1u);
  const QueueStats s = q.stats();
  EXPECT_EQ(s.dropped, 2u);
  EXPECT_EQ(s.depth, 4u);
  EXPECT_EQ(s.pushed, 6u);
  EXPECT_FALSE(s.full_alarm);
  std::vector<std::uint32_t> popped;
  while (auto h = q.pop()) popped.push_back(*h);
  EXPECT_EQ(popped, (std::vector<std::uint32_t>{2, 3, 4, 5}));
}

TEST(BoundedQueue, NeverDropQueueRefusesWhenFullAndRaisesAlarm) {
  BoundedQueue q("imu", 3, QueueOverflowPolicy::kNeverDrop);
  std::uint32_t evicted = BoundedQueue::kNil;
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(q.push(i, evicted), BoundedQueue::PushOutcome::kPushed);
  EXPECT_EQ(q.push(3, evicted), BoundedQueue::PushOutcome::kFull);
  EXPECT_EQ(evicted, BoundedQueue::kNil);
  QueueStats s = q.stats();
  EXPECT_TRUE(s.full_alarm);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.full_events, 1u);
  EXPECT_EQ(q.pop().value(), 0u);
  EXPECT_EQ(q.push(3, evicted), BoundedQueue::PushOutcome::kPushed);
  q.clear_alarm();
  EXPECT_FALSE(q.stats().full_alarm);
}

TEST(BoundedQueue, NeverDropLosesNothingUnderASlowConsumer) {
  constexpr std::uint32_t kCount = 200000;
  BoundedQueue q("encoders", 64, QueueOverflowPolicy::kNeverDrop);
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kCount; ++i) ASSERT_TRUE(q.push_blocking(i, stop));
  });
  std::uint32_t expected = 0;
  while (expected < kCount) {
    if (auto h = q.pop()) {
      ASSERT_EQ(*h, expected);
      ++expected;
      q.complete();
      if (expected % 10000 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  producer.join();
  const QueueStats s = q.stats();
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.pushed, kCount);
  EXPECT_EQ(s.completed, kCount);
  EXPECT_LE(s.high_water, 64u);
}

// Replay at maximum speed pushes lidar packets with back pressure: the drop-oldest queue then waits for
// its consumer instead of evicting.
TEST(BoundedQueue, BackPressureOnADropOldestQueueWaitsInsteadOfEvicting) {
  BoundedQueue q("lidar", 2, QueueOverflowPolicy::kDropOldest);
  std::atomic<bool> stop{false};
  ASSERT_TRUE(q.push_blocking(0, stop));
  ASSERT_TRUE(q.push_blocking(1, stop));
  std::atomic<bool> third_pushed{false};
  std::thread producer([&] {
    EXPECT_TRUE(q.push_blocking(2, stop));
    third_pushed.store(true);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(third_pushed.load()) << "push_blocking evicted instead of waiting";
  EXPECT_EQ(q.pop().value(), 0u);
  producer.join();
  EXPECT_TRUE(third_pushed.load());
  EXPECT_EQ(q.pop().value(), 1u);
  EXPECT_EQ(q.pop().value(), 2u);
  const QueueStats s = q.stats();
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.pushed, 3u);
  EXPECT_EQ(s.full_events, 1u);
  // A stop request ends the wait without pushing.
  ASSERT_TRUE(q.push_blocking(3, stop));
  ASSERT_TRUE(q.push_blocking(4, stop));
  stop.store(true);
  EXPECT_FALSE(q.push_blocking(5, stop));
  EXPECT_EQ(q.stats().dropped, 0u);
}

TEST(BoundedQueue, DropOldestKeepsOrderAndAccountsEveryElementUnderConcurrency) {
  constexpr std::uint32_t kCount = 200000;
  BoundedQueue q("lidar", 32, QueueOverflowPolicy::kDropOldest);
  std::atomic<std::uint64_t> evicted_count{0};
  std::vector<std::uint8_t> seen(kCount, 0);  // producer marks evicted handles, consumer popped ones
  std::vector<std::uint32_t> evicted_handles;
  std::thread producer([&] {
    std::uint32_t evicted = BoundedQueue::kNil;
    for (std::uint32_t i = 0; i < kCount; ++i) {
      if (q.push(i, evicted) == BoundedQueue::PushOutcome::kPushedEvictedOldest) {
        evicted_count.fetch_add(1);
        evicted_handles.push_back(evicted);
      }
    }
  });
  std::uint64_t received = 0;
  std::int64_t last = -1;
  bool ordered = true;
  auto drain_one = [&] {
    if (auto h = q.pop()) {
      ordered = ordered && static_cast<std::int64_t>(*h) > last;
      last = *h;
      ++seen[*h];
      ++received;
      q.complete();
      return true;
    }
    return false;
  };
  while (last < static_cast<std::int64_t>(kCount) - 1) drain_one();
  producer.join();
  while (drain_one()) {
  }
  EXPECT_TRUE(ordered);
  EXPECT_EQ(received + evicted_count.load(), kCount);
  EXPECT_EQ(q.stats().dropped, evicted_count.load());
  for (std::uint32_t h : evicted_handles) ++seen[h];
  std::size_t exactly_once = 0;
  for (std::uint8_t n : seen) exactly_once += n == 1 ? 1 : 0;
  EXPECT_EQ(exactly_once, kCount);  // every handle popped or evicted, none twice
  // Lockstep drain condition: evictions count as completed.
  EXPECT_EQ(q.completed_count(), q.pushed_count());
}

TEST(PacketPool, SlotReturnsToPoolAfterLastConsumerReleases) {
  PacketPool pool("test", 2, 16);
  auto a = pool.acquire();
  auto b = pool.acquire();
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(pool.acquire().has_value());
  EXPECT_EQ(pool.exhausted_count(), 1u);
  pool.publish(*a, 2);
  pool.release(*a);
  EXPECT_FALSE(pool.acquire().has_value());
  pool.release(*a);
  auto c = pool.acquire();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(*c, *a);
  EXPECT_EQ(pool.writable(*c).size(), 16u);
}

}  // namespace
}  // namespace cairn
