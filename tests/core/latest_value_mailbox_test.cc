#include "cairn/core/latest_value_mailbox.h"

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace cairn {
namespace {

TEST(LatestValueMailbox, TakeReturnsNothingBeforeTheFirstPublish) {
  LatestValueMailbox<int> box;
  EXPECT_EQ(box.take(), nullptr);
}

TEST(LatestValueMailbox, TakeReturnsTheNewestValueOnceAndOlderOnesAreSkipped) {
  LatestValueMailbox<int> box;
  for (int v : {1, 2, 3}) {
    box.write_slot() = v;
    box.publish();
  }
  const int* got = box.take();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(*got, 3);
  EXPECT_EQ(box.take(), nullptr);  // nothing new since
  EXPECT_EQ(box.read_slot(), 3);
  EXPECT_EQ(box.published_count(), 3U);
}

TEST(LatestValueMailbox, ProducerNeverOverwritesTheBufferTheConsumerHolds) {
  LatestValueMailbox<int> box;
  box.write_slot() = 10;
  box.publish();
  const int* held = box.take();
  ASSERT_NE(held, nullptr);
  for (int v = 11; v < 20; ++v) {
    box.write_slot() = v;
    box.publish();
  }
  EXPECT_EQ(*held, 10);
  EXPECT_EQ(*box.take(), 19);
}

// After every buffer has grown once, publishing values of that size reuses the same three buffers (a
// copied prototype does not carry a vector's reserved capacity, so warm-up is what sizes them).
TEST(LatestValueMailbox, BuffersKeepTheirCapacitySoSteadyStateDoesNotAllocate) {
  LatestValueMailbox<std::vector<int>> box;
  const int* warm[3];
  for (int i = 0; i < 3; ++i) {
    box.write_slot().assign(800, i);
    warm[i] = box.write_slot().data();
    box.publish();
    ASSERT_NE(box.take(), nullptr);
  }
  for (int i = 0; i < 6; ++i) {
    std::vector<int>& slot = box.write_slot();
    const int* data = slot.data();
    EXPECT_TRUE(data == warm[0] || data == warm[1] || data == warm[2]);
    slot.assign(800, i);
    EXPECT_EQ(slot.data(), data);  // within capacity: no reallocation
    box.publish();
    ASSERT_NE(box.take(), nullptr);
  }
}

// A consumer on another thread sees values in increasing order and each value whole.
TEST(LatestValueMailbox, ConcurrentConsumerSeesMonotonicCompleteValues) {
  struct Pair {
    std::uint64_t a = 0;
    std::uint64_t b = 0;  // always == a
  };
  LatestValueMailbox<Pair> box;
  constexpr std::uint64_t kCount = 200000;
  std::atomic<bool> done{false};
  std::uint64_t last = 0;
  bool torn = false;
  bool backwards = false;
  std::thread consumer([&] {
    while (!done.load(std::memory_order_acquire) || box.published_count() != kCount) {
      if (const Pair* p = box.take()) {
        torn = torn || p->a != p->b;
        backwards = backwards || p->a < last;
        last = p->a;
        if (p->a == kCount) return;
      }
    }
  });
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    Pair& slot = box.write_slot();
    slot.a = i;
    slot.b = i;
    box.publish();
  }
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_FALSE(torn);
  EXPECT_FALSE(backwards);
}

}  // namespace
}  // namespace cairn
