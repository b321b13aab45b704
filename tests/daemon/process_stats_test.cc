#include <time.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "cairn/daemon/process_stats.h"

namespace cairn::daemon {
namespace {

Duration thread_cpu_time() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return Duration::nanoseconds(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec);
}

// Spins until the calling thread itself has used `cpu` of CPU time: the amount of work is fixed even
// when a loaded machine stretches the wall time.
void spin_for_cpu(Duration cpu) {
  const Duration end = thread_cpu_time() + cpu;
  volatile std::uint64_t sink = 0;
  while (thread_cpu_time() < end) {
    for (int i = 0; i < 1000; ++i) sink = sink + static_cast<std::uint64_t>(i);
  }
}

double percent_of(Duration cpu, Duration wall) { return 100.0 * cpu.to_seconds() / wall.to_seconds(); }

TEST(ProcessStatsSampler, RssGrowsAfterTouchingABigAllocation) {
  ProcessStatsSampler sampler;
  const std::uint64_t before = sampler.sample().rss_bytes;
  ASSERT_GT(before, 0U);
  constexpr std::size_t kBytes = 64 * 1024 * 1024;
  auto block = std::make_unique<char[]>(kBytes);
  std::memset(block.get(), 0x5A, kBytes);
  const ProcessUsage after = sampler.sample();
  EXPECT_GE(after.rss_bytes, before + kBytes * 3 / 4);
  EXPECT_GE(after.peak_rss_bytes, after.rss_bytes * 9 / 10);
  EXPECT_EQ(block[kBytes - 1], 0x5A);
}

TEST(ProcessStatsSampler, CpuMatchesTheWorkOfABusyLoopAndFallsWhenIdle) {
  ProcessStatsSampler sampler;
  spin_for_cpu(Duration::milliseconds(200));
  const ProcessUsage busy = sampler.sample();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const ProcessUsage idle = sampler.sample();
  // The process used at least the loop's 200 ms over busy.interval, and little besides it.
  const double expected = percent_of(Duration::milliseconds(200), busy.interval);
  EXPECT_GE(busy.cpu_percent, expected * 0.95);
  EXPECT_LE(busy.cpu_percent, expected * 1.3 + 5.0);
  EXPECT_GE(busy.interval, Duration::milliseconds(195));
  EXPECT_LT(idle.cpu_percent, 10.0);
  EXPECT_GE(idle.interval, Duration::milliseconds(295));
}

TEST(ProcessStatsSampler, AddsTheCpuOfEveryThread) {
  ProcessStatsSampler sampler;
  std::thread other([] { spin_for_cpu(Duration::milliseconds(150)); });
  spin_for_cpu(Duration::milliseconds(150));
  other.join();
  const ProcessUsage usage = sampler.sample();
  EXPECT_GE(usage.cpu_percent, percent_of(Duration::milliseconds(300), usage.interval) * 0.95);
}

TEST(ProcessStatsSampler, CountsLiveThreads) {
  ProcessStatsSampler sampler;
  const std::uint32_t before = sampler.sample().threads;
  ASSERT_GE(before, 1U);
  std::atomic<bool> stop{false};
  std::thread a([&] { while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1)); });
  std::thread b([&] { while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1)); });
  const std::uint32_t during = sampler.sample().threads;
  stop.store(true);
  a.join();
  b.join();
  EXPECT_EQ(during, before + 2);
  // join() returns when the thread's exit clears its tid, which can be just before the kernel drops it
  // from /proc/self/task: wait a little for the count, but a thread that really lives on still fails.
  std::uint32_t after = current_thread_count();
  for (int i = 0; i < 100 && after != before; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    after = current_thread_count();
  }
  EXPECT_EQ(after, before);
}

TEST(ProcessStatsSampler, CountsVoluntaryContextSwitchesOfSleeps) {
  ProcessStatsSampler sampler;
  for (int i = 0; i < 20; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_GE(sampler.sample().voluntary_context_switches, 20U);
}

}  // namespace
}  // namespace cairn::daemon
