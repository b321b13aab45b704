#include "cairn/daemon/recorder_stage.h"

#include "cairn/core/logging.h"

namespace cairn::daemon {
RecorderStage::RecorderStage(const std::filesystem::path& path, const RobotProfile& profile,
                             const RawStreamTable& streams, std::vector<RecorderInput> inputs, bool deterministic)
    : path_(path),
      writer_(std::make_unique<RawRecordingWriter>(path, profile, streams, deterministic)),
      inputs_(std::move(inputs)) {}

bool RecorderStage::poll_once(StageMetrics& metrics) {
  for (std::size_t tried = 0; tried < inputs_.size(); ++tried) {
    RecorderInput& input = inputs_[next_input_];
    next_input_ = (next_input_ + 1) % inputs_.size();
    const auto handle = input.queue->pop();
    if (!handle) continue;
    const Time popped = monotonic_now();
    const PacketSlot& slot = input.pool->slot(*handle);
    metrics.handover_latency.record(popped - slot.enqueue_time);
    const std::span<const std::byte> bytes(slot.data, slot.size);
    if (writer_->write(slot.stream_id, slot.receive_time, bytes)) {
      messages_.fetch_add(1, std::memory_order_relaxed);
      bytes_.fetch_add(bytes.size(), std::memory_order_relaxed);
    } else {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
      metrics.errors.fetch_add(1, std::memory_order_relaxed);
    }
    input.pool->release(*handle);
    input.queue->complete();
    metrics.processed.fetch_add(1, std::memory_order_relaxed);
    metrics.processing_latency.record(monotonic_now() - popped);
    return true;
  }
  return false;
}

void RecorderStage::on_idle(Time /*now*/) {
  if (!writer_->mcap().poll()) write_errors_.fetch_add(1, std::memory_order_relaxed);
  chunks_.store(writer_->mcap().stats().chunks, std::memory_order_relaxed);
}

void RecorderStage::finish() {
  writer_->close();
  const McapWriter::Stats s = writer_->mcap().stats();
  chunks_.store(s.chunks, std::memory_order_relaxed);
  logger("recorder")->info("closed {}: {} messages, {} chunks, {} bytes", path_.string(), s.messages, s.chunks,
                           s.bytes_written);
}

RecorderStats RecorderStage::stats() const {
  return RecorderStats{messages_.load(std::memory_order_relaxed), bytes_.load(std::memory_order_relaxed),
                       write_errors_.load(std::memory_order_relaxed), chunks_.load(std::memory_order_relaxed)};
}

}  // namespace cairn::daemon
