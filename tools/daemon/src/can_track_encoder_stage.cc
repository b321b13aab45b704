#include "cairn/daemon/can_track_encoder_stage.h"

#include <array>
#include <numbers>
#include <optional>

#include "cairn/daemon/packet_input.h"
#include "cairn/daemon/reason_counters.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/can_signal.h"
#include "cairn/drivers/can/track_encoder_decoder.h"

namespace cairn::daemon {

const char* to_string(CanErrorReason reason) {
  switch (reason) {
    case CanErrorReason::kRejectedWire: return "rejected_wire";
    case CanErrorReason::kRejectedShort: return "rejected_short";
    case CanErrorReason::kErrorFrame: return "error_frame";
    case CanErrorReason::kHeartbeatTimeout: return "heartbeat_timeout";
    case CanErrorReason::kEncoderSignal: return "encoder_signal";
  }
  return "unknown";
}

namespace {
constexpr std::size_t kMaxNodes = 8;

struct NodeCounters {
  std::atomic<std::uint32_t> node_id{0};
  std::atomic<std::uint8_t> state{0};
  std::atomic<std::uint8_t> health{0};
  std::atomic<std::uint64_t> heartbeats{0};
  std::atomic<std::uint64_t> timeouts{0};
};
}  // namespace

struct CanTrackEncoderStage::Impl {
  Impl(const SourceOptions& source, BoundedQueue& in, PacketPool& p, MeasurementQueue<Stamped<TrackEncoderSample>>& out,
       bool bp, const std::atomic<bool>& st, bool is_live, const ActuatorEncoderOptions* enc, ActuatorAngleFeed* feed)
      : input(in),
        pool(p),
        output(out),
        back_pressure(bp),
        stop(st),
        live(is_live),
        config_of_source(track_encoder_config_of(source)),
        encoder(enc),
        angle_feed(feed) {
    // Live: supervise from now. Replay: from the first recorded frame, in recorded time (process()).
    if (live) decoder.emplace(config_of_source, monotonic_now());
  }

  void process(const PacketSlot& slot) {
    const auto frame = drivers::decode_wire_frame(std::span<const std::byte>(slot.data, slot.size));
    if (!frame) {
      errors.count(CanErrorReason::kRejectedWire);
      return;
    }
    if (!decoder) decoder.emplace(config_of_source, slot.receive_time);
    if (encoder != nullptr && angle_feed != nullptr && drivers::signal_matches(encoder->signal, *frame)) {
      const auto raw = drivers::read_signal_raw(encoder->signal, frame->payload());
      if (raw) {
        const double angle = static_cast<double>(*raw) / encoder->counts_per_turn * 2.0 * std::numbers::pi;
        if (angle_feed->push_encoder_angle(slot.receive_time, angle)) {
          actuator_angles.fetch_add(1, std::memory_order_relaxed);
        }
      } else {
        errors.count(CanErrorReason::kEncoderSignal);
      }
    }
    const auto sample = decoder->decode(*frame, slot.receive_time);
    if (sample && *sample) {
      const TrackEncoderSample& s = **sample;
      const Stamped<TrackEncoderSample> stamped{s, s.device_time.value_or(s.receive_time), false};
      if (output.publish(stamped, back_pressure, stop)) {
        samples.fetch_add(1, std::memory_order_relaxed);
      } else {
        lost.fetch_add(1, std::memory_order_relaxed);
      }
    }
    decoder->update(slot.receive_time);
    publish_counters();
  }

  void publish_counters() {
    if (!decoder) return;
    const drivers::TrackEncoderDecoderStats& d = decoder->stats();
    frames.store(d.frames, std::memory_order_relaxed);
    signal_frames.store(d.signal_frames, std::memory_order_relaxed);
    sync_frames.store(d.sync_frames, std::memory_order_relaxed);
    heartbeat_frames.store(d.heartbeat_frames, std::memory_order_relaxed);
    ignored_frames.store(d.ignored_frames, std::memory_order_relaxed);
    unpaired.store(d.unpaired, std::memory_order_relaxed);
    // Reasons counted by the decoder: add what is new since the last call.
    if (d.rejected_short > seen_short) errors.count(CanErrorReason::kRejectedShort, d.rejected_short - seen_short);
    if (d.error_frames > seen_error_frames) errors.count(CanErrorReason::kErrorFrame, d.error_frames - seen_error_frames);
    seen_short = d.rejected_short;
    seen_error_frames = d.error_frames;
    if (const drivers::CanopenHeartbeatMonitor* hb = decoder->heartbeat_monitor()) {
      std::uint64_t timeouts = 0;
      const auto& list = hb->nodes();
      for (std::size_t i = 0; i < list.size() && i < kMaxNodes; ++i) {
        nodes[i].node_id.store(list[i].node_id, std::memory_order_relaxed);
        nodes[i].state.store(static_cast<std::uint8_t>(list[i].state), std::memory_order_relaxed);
        nodes[i].health.store(static_cast<std::uint8_t>(list[i].health), std::memory_order_relaxed);
        nodes[i].heartbeats.store(list[i].heartbeats, std::memory_order_relaxed);
        nodes[i].timeouts.store(list[i].timeouts, std::memory_order_relaxed);
        timeouts += list[i].timeouts;
      }
      node_count.store(static_cast<std::uint32_t>(std::min(list.size(), kMaxNodes)), std::memory_order_relaxed);
      if (timeouts > seen_timeouts) errors.count(CanErrorReason::kHeartbeatTimeout, timeouts - seen_timeouts);
      seen_timeouts = timeouts;
      all_operational.store(hb->all_operational(), std::memory_order_relaxed);
    }
  }

  BoundedQueue& input;
  PacketPool& pool;
  MeasurementQueue<Stamped<TrackEncoderSample>>& output;
  bool back_pressure;
  const std::atomic<bool>& stop;
  bool live;
  drivers::TrackEncoderConfig config_of_source;
  std::optional<drivers::TrackEncoderDecoder> decoder;
  const ActuatorEncoderOptions* encoder;
  ActuatorAngleFeed* angle_feed;
  std::uint64_t seen_short = 0;
  std::uint64_t seen_error_frames = 0;
  std::uint64_t seen_timeouts = 0;

  ReasonCounters<CanErrorReason, kCanErrorReasonCount> errors;
  std::atomic<std::uint64_t> frames{0};
  std::atomic<std::uint64_t> signal_frames{0};
  std::atomic<std::uint64_t> sync_frames{0};
  std::atomic<std::uint64_t> heartbeat_frames{0};
  std::atomic<std::uint64_t> ignored_frames{0};
  std::atomic<std::uint64_t> unpaired{0};
  std::atomic<std::uint64_t> samples{0};
  std::atomic<std::uint64_t> lost{0};
  std::atomic<std::uint64_t> actuator_angles{0};
  std::atomic<bool> all_operational{false};
  std::array<NodeCounters, kMaxNodes> nodes;
  std::atomic<std::uint32_t> node_count{0};
};

CanTrackEncoderStage::CanTrackEncoderStage(const SourceOptions& source, BoundedQueue& input, PacketPool& pool,
                                           MeasurementQueue<Stamped<TrackEncoderSample>>& output, bool back_pressure,
                                           const std::atomic<bool>& stop, bool live,
                                           const ActuatorEncoderOptions* actuator_encoder, ActuatorAngleFeed* angle_feed)
    : impl_(std::make_unique<Impl>(source, input, pool, output, back_pressure, stop, live, actuator_encoder,
                                   angle_feed)) {}

CanTrackEncoderStage::~CanTrackEncoderStage() = default;

bool CanTrackEncoderStage::poll_once(StageMetrics& metrics) {
  return consume_packet(impl_->input, impl_->pool, metrics, [this, &metrics](const PacketSlot& slot) {
    const std::uint64_t before = impl_->errors.total();
    impl_->process(slot);
    metrics.errors.fetch_add(impl_->errors.total() - before, std::memory_order_relaxed);
  });
}

void CanTrackEncoderStage::on_idle(Time now) {
  if (!impl_->live || !impl_->decoder) return;
  impl_->decoder->update(now);
  impl_->publish_counters();
}

CanTrackEncoderStageStats CanTrackEncoderStage::stats() const {
  const Impl& i = *impl_;
  CanTrackEncoderStageStats s;
  s.frames = i.frames.load();
  s.signal_frames = i.signal_frames.load();
  s.sync_frames = i.sync_frames.load();
  s.heartbeat_frames = i.heartbeat_frames.load();
  s.ignored_frames = i.ignored_frames.load();
  s.unpaired = i.unpaired.load();
  s.samples = i.samples.load();
  s.samples_lost = i.lost.load();
  s.actuator_angles = i.actuator_angles.load();
  s.decode_errors = i.errors.total();
  s.errors_by_reason = i.errors.by_name();
  s.all_operational = i.all_operational.load();
  for (std::uint32_t k = 0; k < i.node_count.load(); ++k) {
    CanNodeStats n;
    n.node_id = i.nodes[k].node_id.load();
    n.state = drivers::to_string(static_cast<drivers::CanopenNmtState>(i.nodes[k].state.load()));
    n.health = drivers::to_string(static_cast<drivers::NodeHealth>(i.nodes[k].health.load()));
    n.heartbeats = i.nodes[k].heartbeats.load();
    n.timeouts = i.nodes[k].timeouts.load();
    s.nodes.push_back(std::move(n));
  }
  return s;
}

}  // namespace cairn::daemon
