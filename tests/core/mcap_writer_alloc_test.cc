// McapWriter::write() is on the recorder's hot path: once the chunk buffers have grown, writing and
// closing chunks must not allocate (the summary's chunk index list grows geometrically, rarely).

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/mcap_writer.h"

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cairn {
namespace {

void write_chunks(McapWriter& writer, std::uint16_t a, std::uint16_t b, int messages, Time& t,
                  const std::vector<std::byte>& data) {
  for (int i = 0; i < messages; ++i) {
    ASSERT_TRUE(writer.write(i % 3 == 0 ? b : a, t, t, data));
    t += Duration::microseconds(100);
  }
}

TEST(McapWriterAllocation, WriteAndChunkFlushDoNotAllocateOnceBuffersHaveGrown) {
  for (McapCompression compression : {McapCompression::kZstd, McapCompression::kLz4, McapCompression::kNone}) {
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("cairn_mcap_alloc_test_" + std::to_string(::getpid()) + ".mcap");
    McapWriterOptions options;
    options.compression = compression;
    options.chunk_size_bytes = 64 << 10;
    options.chunk_max_duration = Duration::seconds(60.0);
    McapWriter writer(path, options);
    const auto a = writer.add_channel("/a", "raw", 0);
    const auto b = writer.add_channel("/b", "raw", 0);
    const std::vector<std::byte> data(1206, std::byte{0x42});
    Time t = Time::from_ns(1);
    write_chunks(writer, a, b, 2000, t, data);  // ~40 chunks: every buffer reaches its working size

    const std::uint64_t chunks_before = writer.stats().chunks;
    const std::uint64_t before = g_allocations.load();
    write_chunks(writer, a, b, 2000, t, data);
    const std::uint64_t allocations = g_allocations.load() - before;
    const std::uint64_t chunks = writer.stats().chunks - chunks_before;
    EXPECT_GE(chunks, 30u);
    EXPECT_LE(allocations, 3u) << allocations << " allocations over " << chunks << " chunk flushes";
    writer.close();
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace cairn
