#include "cairn/daemon/replay_source.h"

#include <algorithm>
#include <cstring>

#include "cairn/core/logging.h"

namespace cairn::daemon {

ReplaySource::ReplaySource(const std::filesystem::path& path, const RawStreamTable& streams,
                           std::vector<RawPacketFanout*> fanouts, std::vector<SourceCounters*> counters,
                           ReplayOptions options, std::function<void()> wait_drained)
    : reader_(path),
      streams_(streams),
      fanouts_(std::move(fanouts)),
      counters_(std::move(counters)),
      options_(options),
      wait_drained_(std::move(wait_drained)) {
  for (const McapChannel& channel : reader_.channels()) {
    if (const auto stream = streams_.find_by_topic(channel.topic)) {
      stream_of_channel_[channel.id] = *stream;
    } else {
      unknown_topics_.push_back(channel.topic);
    }
  }
  if (stream_of_channel_.empty() && !reader_.channels().empty()) {
    std::string topics;
    for (const McapChannel& c : reader_.channels()) topics += (topics.empty() ? "" : ", ") + c.topic;
    throw std::runtime_error("replay " + path.string() + ": none of its topics (" + topics +
                             ") belongs to a source of this profile");
  }
}

ReplaySource::~ReplaySource() { join(); }

void ReplaySource::start(const std::atomic<bool>& stop) {
  metrics_.beat(monotonic_now());
  metrics_.running.store(true);
  thread_ = std::thread([this, &stop] {
    run(stop);
    metrics_.running.store(false);
    finished_.store(true);
  });
}

void ReplaySource::join() {
  if (thread_.joinable()) thread_.join();
}

void ReplaySource::run(const std::atomic<bool>& stop) {
  wall_start_ = monotonic_now();
  auto visit = [&](const McapMessageView& m) { return deliver(m, stop); };
  const McapReadResult result =
      reader_.has_summary() ? reader_.read_messages_indexed(visit) : reader_.read_messages(visit);
  stats_.file_truncated = result.truncated;
  stats_.read_error = result.error;
  if (result.truncated) {
    logger("replay")->warn("recording ends in an incomplete record at byte {} (killed recorder?); replayed what is complete",
                           result.valid_end_offset);
  } else if (!result.error.empty() && !result.stopped_by_visitor) {
    logger("replay")->error("reading the recording failed: {}", result.error);
  }
}

bool ReplaySource::deliver(const McapMessageView& message, const std::atomic<bool>& stop) {
  metrics_.beat(monotonic_now());
  if (stop.load(std::memory_order_relaxed)) return false;
  const auto it = stream_of_channel_.find(message.channel_id);
  if (it == stream_of_channel_.end()) {
    ++stats_.skipped_unknown_channel;
    return true;
  }
  if (stats_.messages == 0) stats_.first_log_time = message.log_time;
  stats_.last_log_time = std::max(stats_.last_log_time, message.log_time);
  ++stats_.messages;

  if (options_.rate > 0.0) {
    const double offset_s = (message.log_time - stats_.first_log_time).to_seconds() / options_.rate;
    const Time due = wall_start_ + Duration::seconds(offset_s);
    while (monotonic_now() < due && !stop.load(std::memory_order_relaxed)) {
      const Duration left = due - monotonic_now();
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min(left.ns(), std::int64_t{20000000})));
      metrics_.beat(monotonic_now());
    }
  }

  const RawStream& stream = streams_[it->second];
  RawPacketFanout& fanout = *fanouts_[stream.source_index];
  SourceCounters& counters = *counters_[stream.source_index];
  PacketPool& pool = fanout.pool();
  std::optional<std::uint32_t> handle = pool.acquire();
  while (!handle) {
    // A recording is never dropped at the source: wait for the consumers.
    if (stop.load(std::memory_order_relaxed)) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    metrics_.beat(monotonic_now());
    handle = pool.acquire();
  }
  PacketSlot& slot = pool.slot(*handle);
  std::size_t size = message.data.size();
  if (size > pool.slot_capacity()) {
    size = pool.slot_capacity();
    ++stats_.truncated_to_slot;
    counters.truncated.fetch_add(1, std::memory_order_relaxed);
  }
  if (size > 0) std::memcpy(slot.data, message.data.data(), size);
  slot.size = static_cast<std::uint32_t>(size);
  slot.stream_id = stream.id;
  slot.kind = stream.kind;
  slot.receive_time = message.log_time;
  counters.packets.fetch_add(1, std::memory_order_relaxed);
  counters.bytes.fetch_add(size, std::memory_order_relaxed);
  counters.last_packet_ns.store(monotonic_now().ns(), std::memory_order_relaxed);
  metrics_.processed.fetch_add(1, std::memory_order_relaxed);
  const bool back_pressure = options_.rate <= 0.0 || options_.lockstep;
  fanout.publish(*handle, back_pressure, stop);
  if (options_.lockstep && wait_drained_) wait_drained_();
  return true;
}

}  // namespace cairn::daemon
