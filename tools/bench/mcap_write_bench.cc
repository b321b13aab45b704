// McapWriter throughput: MB/s of message payload written to a file in the temp directory (page cache,
// no fsync), for lidar-packet-sized (1206 B) and 64 KiB messages with zstd level 1, lz4 and no
// compression. Each iteration records 64 MiB into a fresh file, close() (summary) included.
//
// Payloads imitate sensor data rather than random bytes: VLP-16-like packets (smooth ranges with noise,
// rising azimuth) and float32 point blocks, drawn from a pool larger than the zstd window so the
// compressor cannot just match earlier identical messages.

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cairn/core/mcap_writer.h"

namespace {

using cairn::McapCompression;

std::vector<std::vector<std::byte>> make_pool(std::size_t message_size, std::size_t pool_bytes) {
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  std::vector<std::vector<std::byte>> pool(std::max<std::size_t>(8, pool_bytes / message_size));
  std::uint16_t azimuth = 0;
  for (auto& m : pool) {
    m.resize(message_size);
    if (message_size == 1206) {
      // 12 blocks of: flag 0xFFEE, azimuth, 32 x (range mm u16, reflectivity u8); then time + factory.
      std::size_t p = 0;
      for (int block = 0; block < 12; ++block) {
        m[p++] = std::byte{0xFF};
        m[p++] = std::byte{0xEE};
        azimuth = static_cast<std::uint16_t>((azimuth + 20) % 36000);
        m[p++] = static_cast<std::byte>(azimuth);
        m[p++] = static_cast<std::byte>(azimuth >> 8);
        for (int laser = 0; laser < 32; ++laser) {
          const float range_m = 8.0f + 4.0f * std::sin(static_cast<float>(azimuth) * 0.001f + static_cast<float>(laser)) +
                                noise(rng);
          const auto range = static_cast<std::uint16_t>(range_m * 500.0f);  // 2 mm units
          m[p++] = static_cast<std::byte>(range);
          m[p++] = static_cast<std::byte>(range >> 8);
          m[p++] = static_cast<std::byte>(rng() % 40 + 10);
        }
      }
      const std::uint32_t t = static_cast<std::uint32_t>(rng());
      std::memcpy(&m[p], &t, 4);
      m[p + 4] = std::byte{0x37};
      m[p + 5] = std::byte{0x22};
    } else {
      // x, y, z, intensity float32 points on a noisy ring.
      const std::size_t points = message_size / 16;
      for (std::size_t i = 0; i < points; ++i) {
        const float a = static_cast<float>(i) * 0.003f + static_cast<float>(azimuth) * 0.01f;
        const float v[4] = {10.0f * std::cos(a) + noise(rng), 10.0f * std::sin(a) + noise(rng), -1.5f + noise(rng),
                            static_cast<float>(rng() % 256)};
        std::memcpy(&m[i * 16], v, 16);
      }
      ++azimuth;
    }
  }
  return pool;
}

void BM_McapWrite(benchmark::State& state, McapCompression compression) {
  const auto message_size = static_cast<std::size_t>(state.range(0));
  const auto pool = make_pool(message_size, 8 << 20);
  const std::size_t per_iteration = (64u << 20) / message_size;
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("cairn_bench_mcap_" + std::to_string(::getpid()) + ".mcap");
  cairn::McapWriterOptions options;
  options.compression = compression;
  options.zstd_level = 1;
  std::uint64_t file_bytes = 0;
  std::uint64_t payload_bytes = 0;
  for (auto _ : state) {
    cairn::McapWriter writer(path, options);
    const auto channel = writer.add_channel("/lidar/packets", "cdr", 0);
    cairn::Time t = cairn::Time::from_ns(1'000'000'000);
    for (std::size_t i = 0; i < per_iteration; ++i) {
      const auto& m = pool[i % pool.size()];
      if (!writer.write(channel, t, t, m)) state.SkipWithError("write failed");
      t += cairn::Duration::microseconds(1327);
    }
    writer.close();
    file_bytes += writer.stats().bytes_written;
    payload_bytes += per_iteration * message_size;
  }
  std::filesystem::remove(path);
  state.SetBytesProcessed(static_cast<std::int64_t>(payload_bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * per_iteration));
  state.counters["ratio"] = static_cast<double>(payload_bytes) / static_cast<double>(std::max<std::uint64_t>(file_bytes, 1));
}

BENCHMARK_CAPTURE(BM_McapWrite, zstd1, McapCompression::kZstd)->Arg(1206)->Arg(64 << 10)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_McapWrite, lz4, McapCompression::kLz4)->Arg(1206)->Arg(64 << 10)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_McapWrite, none, McapCompression::kNone)->Arg(1206)->Arg(64 << 10)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
