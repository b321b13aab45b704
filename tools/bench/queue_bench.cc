// Hand-over cost of the pipeline's BoundedQueue between two threads: throughput (messages/s) and
// hand-over latency (push -> pop, p50/p99), for both overflow policies, versus moodycamel's
// ReaderWriterQueue (Debian libreaderwriterqueue-dev) as a reference SPSC queue.
#include <atomic>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <readerwriterqueue/readerwriterqueue.h>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/latency_histogram.h"
#include "cairn/core/time.h"

namespace {

void BM_BoundedQueueThroughput(benchmark::State& state) {
  const auto policy = state.range(0) == 0 ? cairn::QueueOverflowPolicy::kNeverDrop : cairn::QueueOverflowPolicy::kDropOldest;
  constexpr std::uint32_t kMessages = 1 << 20;
  for (auto _ : state) {
    cairn::BoundedQueue q("bench", 4096, policy);
    std::atomic<bool> stop{false};
    std::uint64_t received = 0;
    std::thread consumer([&] {
      std::uint32_t last = 0;
      while (last + 1 < kMessages) {
        if (auto h = q.pop()) {
          last = *h;
          ++received;
        }
      }
    });
    for (std::uint32_t i = 0; i < kMessages; ++i) {
      if (policy == cairn::QueueOverflowPolicy::kNeverDrop) {
        q.push_blocking(i, stop);
      } else {
        std::uint32_t evicted = 0;
        q.push(i, evicted);
      }
    }
    consumer.join();
    state.counters["dropped"] = static_cast<double>(q.stats().dropped);
    benchmark::DoNotOptimize(received);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kMessages);
}
BENCHMARK(BM_BoundedQueueThroughput)->Arg(0)->Arg(1)->ArgNames({"drop_oldest"})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_ReaderWriterQueueThroughput(benchmark::State& state) {
  constexpr std::uint32_t kMessages = 1 << 20;
  for (auto _ : state) {
    moodycamel::ReaderWriterQueue<std::uint32_t> q(4096);
    std::thread consumer([&] {
      std::uint32_t v = 0;
      std::uint32_t last = 0;
      while (last + 1 < kMessages) {
        if (q.try_dequeue(v)) last = v;
      }
    });
    for (std::uint32_t i = 0; i < kMessages; ++i) {
      while (!q.try_enqueue(i)) {
      }
    }
    consumer.join();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kMessages);
}
BENCHMARK(BM_ReaderWriterQueueThroughput)->UseRealTime()->Unit(benchmark::kMillisecond);

// Latency: the producer stamps each handle's send time; the consumer, spinning as a busy stage does,
// records pop time - push time. Paced at one message every 20 µs (a lidar packet is every 1.3 ms).
void BM_BoundedQueueHandOverLatency(benchmark::State& state) {
  constexpr std::uint32_t kMessages = 20000;
  cairn::LatencyHistogram histogram;
  for (auto _ : state) {
    cairn::BoundedQueue q("bench", 1024, cairn::QueueOverflowPolicy::kNeverDrop);
    std::vector<std::int64_t> sent_ns(kMessages);
    std::atomic<bool> stop{false};
    std::thread consumer([&] {
      std::uint32_t received = 0;
      while (received < kMessages) {
        if (auto h = q.pop()) {
          histogram.record(cairn::monotonic_now() - cairn::Time::from_ns(sent_ns[*h]));
          ++received;
        }
      }
    });
    for (std::uint32_t i = 0; i < kMessages; ++i) {
      const cairn::Time due = cairn::monotonic_now() + cairn::Duration::microseconds(20);
      sent_ns[i] = cairn::monotonic_now().ns();
      q.push_blocking(i, stop);
      while (cairn::monotonic_now() < due) {
      }
    }
    consumer.join();
  }
  state.counters["p50_us"] = histogram.quantile(0.5).to_seconds() * 1e6;
  state.counters["p99_us"] = histogram.quantile(0.99).to_seconds() * 1e6;
  state.counters["max_us"] = histogram.max().to_seconds() * 1e6;
}
BENCHMARK(BM_BoundedQueueHandOverLatency)->Iterations(3)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
