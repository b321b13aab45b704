#include "cairn/daemon/candump_stream_source.h"

#include <array>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "cairn/core/logging.h"
#include "cairn/drivers/can/candump_stream_splitter.h"
#include "cairn/drivers/transport/byte_stream_reader.h"

namespace cairn::daemon {
namespace {
constexpr Duration kReceiveTimeout = Duration::milliseconds(20);
constexpr std::size_t kReadChunkBytes = 4096;

class CandumpStreamSource final : public DeviceSource, drivers::CandumpStreamSink {
 public:
  CandumpStreamSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                      SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority),
        reader_(open_reader(options)),
        splitter_(drivers::CandumpStreamSplitterOptions{options.can.fd_frames}),
        rejected_log_(Duration::seconds(5.0)) {}

 private:
  static drivers::ByteStreamReader open_reader(const SourceOptions& options) {
    drivers::ByteStreamReaderOptions o;
    o.path = options.can.candump_stream_path;
    try {
      return drivers::ByteStreamReader(o);
    } catch (const std::exception& e) {
      throw std::runtime_error("source '" + options.name + "': candump " + e.what());
    }
  }

  void run(const std::atomic<bool>& stop) override {
    stop_ = &stop;
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      const drivers::ReceiveResult r = reader_.read(chunk_, kReceiveTimeout);
      counters_.reopen_attempts.store(reader_.reopen_counts().attempts, std::memory_order_relaxed);
      if (r.status == drivers::ReceiveStatus::kDisconnected) {
        counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        splitter_.discard_partial_line();  // its tail went with the writer
        logger("daemon")->warn("source '{}': candump stream {} closed by its writer; reopening every 0.5 s",
                               options_.name, reader_.path());
        continue;
      }
      if (!r.ok()) {
        if (!r.timed_out()) counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      receive_time_ = r.receive_time;
      splitter_.feed(std::span<const std::byte>(chunk_.data(), r.bytes), *this);
      const drivers::CandumpStreamStats& s = splitter_.stats();
      if (s.rejected_lines() > reported_rejections_) {
        counters_.malformed.store(s.rejected_lines(), std::memory_order_relaxed);
        reported_rejections_ = s.rejected_lines();
        rejected_log_.warn(*logger("daemon"), "source '{}': candump stream {}: {} ({} lines rejected)", options_.name,
                           reader_.path(), s.last_error, s.rejected_lines());
      }
    }
  }

  void on_frame(const drivers::CandumpStreamFrame& frame) override {
    PacketPool& pool = fanout_.pool();
    std::uint32_t handle = pool.acquire().value_or(PacketPool::kNil);
    while (handle == PacketPool::kNil) {
      // Encoder frames are never dropped here: wait for the consumers to return a slot.
      counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
      if (stop_->load(std::memory_order_relaxed)) return;
      metrics_.beat(monotonic_now());
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      handle = pool.acquire().value_or(PacketPool::kNil);
    }
    const std::span<std::byte> slot = pool.writable(handle);
    if (slot.size() < frame.wire.size()) {
      counters_.truncated.fetch_add(1, std::memory_order_relaxed);
      pool.publish(handle, 1);
      pool.release(handle);
      return;
    }
    std::memcpy(slot.data(), frame.wire.data(), frame.wire.size());
    deliver(handle, stream_ids_[0], receive_time_, frame.wire.size(), *stop_);
  }

  drivers::ByteStreamReader reader_;
  drivers::CandumpStreamSplitter splitter_;
  std::array<std::byte, kReadChunkBytes> chunk_{};
  Time receive_time_;
  const std::atomic<bool>* stop_ = nullptr;
  std::uint64_t reported_rejections_ = 0;
  RateLimitedLog rejected_log_;
};
}  // namespace

std::unique_ptr<DeviceSource> make_candump_stream_source(const SourceOptions& options,
                                                         std::vector<std::uint16_t> stream_ids,
                                                         RawPacketFanout& fanout, SourceCounters& counters,
                                                         int realtime_priority) {
  return std::make_unique<CandumpStreamSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
}

}  // namespace cairn::daemon
