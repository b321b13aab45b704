#include "cairn/daemon/dosimeter_stage.h"

#include <mutex>

#include "cairn/core/logging.h"
#include "cairn/daemon/packet_input.h"
#include "cairn/drivers/dosimeter/bgeigie_stream_parser.h"

namespace cairn::daemon {

struct DosimeterStage::Impl final : drivers::BgeigieReadingSink {
  Impl(const SourceOptions& s, BoundedQueue& in, PacketPool& p, std::atomic<std::uint64_t>* fd)
      : source(s.name), input(in), pool(p), frames_decoded(fd) {}

  void on_reading(const drivers::BgeigieReading& reading, Time /*receive_time*/) override {
    readings.fetch_add(1, std::memory_order_relaxed);
    if (frames_decoded != nullptr) frames_decoded->fetch_add(1, std::memory_order_relaxed);
    if (!reading.counts_valid) return;
    valid.fetch_add(1, std::memory_order_relaxed);
    const double rate = reading.dose_rate_usv_per_h();
    last_rate.store(rate, std::memory_order_relaxed);
    last_cpm.store(reading.counts_per_minute, std::memory_order_relaxed);
    if (rate > max_rate.load(std::memory_order_relaxed)) max_rate.store(rate, std::memory_order_relaxed);
  }

  void process(const PacketSlot& slot, StageMetrics& metrics) {
    chunks.fetch_add(1, std::memory_order_relaxed);
    bytes.fetch_add(slot.size, std::memory_order_relaxed);
    const std::uint64_t rejected_before = parser.counters().rejected;
    parser.feed(std::span<const std::byte>(slot.data, slot.size), slot.receive_time, *this);
    const drivers::BgeigieStreamCounters& c = parser.counters();
    lines.store(c.lines, std::memory_order_relaxed);
    overlong.store(c.overlong, std::memory_order_relaxed);
    if (c.rejected > rejected_before) {
      errors.store(c.rejected, std::memory_order_relaxed);
      metrics.errors.fetch_add(c.rejected - rejected_before, std::memory_order_relaxed);
      {
        std::lock_guard lock(error_mutex);
        last_error = c.last_error;
      }
      rejected_log.warn(*logger("daemon"), "source '{}': dosimeter line rejected: {}", source, c.last_error);
    }
  }

  std::string source;
  BoundedQueue& input;
  PacketPool& pool;
  std::atomic<std::uint64_t>* frames_decoded;
  drivers::BgeigieStreamParser parser;
  RateLimitedLog rejected_log{Duration::seconds(5.0)};
  std::atomic<std::uint64_t> chunks{0}, bytes{0}, lines{0}, readings{0}, valid{0}, errors{0}, overlong{0};
  std::atomic<double> last_rate{0.0}, max_rate{0.0};
  std::atomic<std::uint32_t> last_cpm{0};
  mutable std::mutex error_mutex;  // only on the error path and in stats()
  std::string last_error;
};

DosimeterStage::DosimeterStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                               std::atomic<std::uint64_t>* frames_decoded)
    : impl_(std::make_unique<Impl>(source, input, pool, frames_decoded)) {}

DosimeterStage::~DosimeterStage() = default;

bool DosimeterStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics,
                        [this, &metrics](const PacketSlot& slot) { impl_->process(slot, metrics); });
}

DosimeterStageStats DosimeterStage::stats() const {
  const Impl& i = *impl_;
  DosimeterStageStats s;
  s.chunks = i.chunks.load();
  s.bytes = i.bytes.load();
  s.lines = i.lines.load();
  s.readings = i.readings.load();
  s.valid_readings = i.valid.load();
  s.decode_errors = i.errors.load();
  s.overlong_lines = i.overlong.load();
  s.last_dose_rate_usv_h = i.last_rate.load();
  s.max_dose_rate_usv_h = i.max_rate.load();
  s.last_cpm = i.last_cpm.load();
  std::lock_guard lock(i.error_mutex);
  s.last_error = i.last_error;
  return s;
}

}  // namespace cairn::daemon
