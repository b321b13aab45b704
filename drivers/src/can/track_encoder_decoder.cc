#include "cairn/drivers/can/track_encoder_decoder.h"

#include <algorithm>
#include <stdexcept>

namespace cairn::drivers {
namespace {

void check(const CanSignalSpec& spec, const char* what) {
  if (auto valid = validate_signal_spec(spec); !valid) {
    throw std::invalid_argument(std::string(what) + ": " + valid.error().message);
  }
}

}  // namespace

TrackEncoderDecoder::TrackEncoderDecoder(const TrackEncoderConfig& config, Time start) : canopen_(config.canopen) {
  left_.spec = config.left;
  right_.spec = config.right;
  for (SideState* side : {&left_, &right_}) {
    check(side->spec.velocity, "velocity signal");
    if (side->spec.position) {
      check(*side->spec.position, "position signal");
      side->position_unwrapper = CounterUnwrapper(8U * side->spec.position->length_bytes);
    }
  }
  if (canopen_) {
    heartbeat_.emplace(std::vector<std::uint8_t>{canopen_->left_node_id, canopen_->right_node_id},
                       canopen_->heartbeat_timeout, start);
  }
}

Result<bool> TrackEncoderDecoder::apply(SideState& side, const CanFrame& frame, Time time) {
  bool matched = false;
  if (side.spec.position && signal_matches(*side.spec.position, frame)) {
    auto raw = read_signal_raw(*side.spec.position, frame.payload());
    if (!raw) return raw.error();
    side.ticks = side.spec.position->counter_wrap ? side.position_unwrapper.unwrap(*raw) : *raw;
    matched = true;
  }
  if (signal_matches(side.spec.velocity, frame)) {
    auto raw = read_signal_raw(side.spec.velocity, frame.payload());
    if (!raw) return raw.error();
    if (side.have_velocity) ++stats_.unpaired;
    side.have_velocity = true;
    side.velocity_m_s = static_cast<double>(*raw) * side.spec.velocity.scale;
    side.velocity_time = time;
    matched = true;
  }
  return matched;
}

Result<std::optional<TrackEncoderSample>> TrackEncoderDecoder::decode(std::span<const std::byte> wire,
                                                                      Time receive_time) {
  auto frame = decode_wire_frame(wire);
  if (!frame) {
    ++stats_.frames;
    ++stats_.rejected_wire;
    return frame.error();
  }
  return decode(*frame, receive_time);
}

Result<std::optional<TrackEncoderSample>> TrackEncoderDecoder::decode(const CanFrame& frame, Time receive_time) {
  ++stats_.frames;
  if (frame.error) {
    ++stats_.error_frames;
    return std::optional<TrackEncoderSample>();
  }
  if (canopen_) {
    if (!frame.extended && !frame.rtr && frame.id == kCanopenSyncCobId && frame.len <= 1) {
      ++stats_.sync_frames;
      for (SideState* side : {&left_, &right_}) {
        if (side->have_velocity) ++stats_.unpaired;
        side->have_velocity = false;
      }
      sync_time_ = receive_time;
      return std::optional<TrackEncoderSample>();
    }
    if (heartbeat_->on_frame(frame, receive_time)) {
      ++stats_.heartbeat_frames;
      return std::optional<TrackEncoderSample>();
    }
  }
  auto left = apply(left_, frame, receive_time);
  if (!left) {
    ++stats_.rejected_short;
    return Error{"left track: " + left.error().message};
  }
  auto right = apply(right_, frame, receive_time);
  if (!right) {
    ++stats_.rejected_short;
    return Error{"right track: " + right.error().message};
  }
  if (!*left && !*right) {
    ++stats_.ignored_frames;
    return std::optional<TrackEncoderSample>();
  }
  ++stats_.signal_frames;
  if (!left_.have_velocity || !right_.have_velocity) return std::optional<TrackEncoderSample>();

  TrackEncoderSample sample;
  sample.receive_time = std::max(left_.velocity_time, right_.velocity_time);
  if (canopen_ && canopen_->sync_timestamps && sync_time_) sample.device_time = sync_time_;
  sample.left_velocity_m_s = left_.velocity_m_s;
  sample.right_velocity_m_s = right_.velocity_m_s;
  sample.left_ticks = left_.ticks;
  sample.right_ticks = right_.ticks;
  left_.have_velocity = false;
  right_.have_velocity = false;
  ++stats_.samples;
  return std::optional<TrackEncoderSample>(sample);
}

void TrackEncoderDecoder::update(Time now) {
  if (heartbeat_) heartbeat_->update(now);
}

}  // namespace cairn::drivers
