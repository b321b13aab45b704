#include "cairn/daemon/gpio_edge_stage.h"

#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"

namespace cairn::daemon {
namespace {
enum class GpioErrorReason : std::uint8_t { kMalformedRecord };
constexpr std::size_t kGpioErrorReasonCount = 1;
const char* to_string(GpioErrorReason) { return "malformed_record"; }
}  // namespace

struct GpioEdgeStage::Impl {
  Impl(const SourceOptions& source, BoundedQueue& in, PacketPool& p, ActuatorAngleFeed* f)
      : input(in), pool(p), feed(f), gpio(source.gpio) {}

  BoundedQueue& input;
  PacketPool& pool;
  ActuatorAngleFeed* feed;
  GpioTransportOptions gpio;
  ReasonCounters<GpioErrorReason, kGpioErrorReasonCount> errors;
  std::atomic<std::uint64_t> records{0};
  std::atomic<std::uint64_t> pulses{0};
  std::atomic<std::uint64_t> other_direction{0};
  std::atomic<std::uint64_t> overflows{0};

  void process(const PacketSlot& slot) {
    records.fetch_add(1, std::memory_order_relaxed);
    const auto record = drivers::decode_gpio_edge_record(std::span<const std::byte>(slot.data, slot.size));
    if (!record) {
      errors.count(GpioErrorReason::kMalformedRecord, 1);
      return;
    }
    if (!gpio.selects(record->edge.direction)) {
      other_direction.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (feed == nullptr) return;
    if (feed->push_index_pulse(record->edge)) {
      pulses.fetch_add(1, std::memory_order_relaxed);
    } else {
      overflows.fetch_add(1, std::memory_order_relaxed);
    }
  }
};

GpioEdgeStage::GpioEdgeStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool, ActuatorAngleFeed* feed)
    : impl_(std::make_unique<Impl>(source, input, pool, feed)) {}

GpioEdgeStage::~GpioEdgeStage() = default;

bool GpioEdgeStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

GpioEdgeStageStats GpioEdgeStage::stats() const {
  const Impl& i = *impl_;
  GpioEdgeStageStats s;
  s.records = i.records.load();
  s.pulses = i.pulses.load();
  s.other_direction = i.other_direction.load();
  s.feed_overflows = i.overflows.load();
  s.decode_errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  return s;
}

}  // namespace cairn::daemon
