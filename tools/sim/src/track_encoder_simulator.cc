#include "cairn/sim/track_encoder_simulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace cairn::sim {
namespace {

void put_i32le(drivers::CanFrame& f, std::size_t at, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>((u >> (8 * i)) & 0xFF);
}

std::int32_t saturate(double v) {
  return static_cast<std::int32_t>(std::llround(std::clamp(v, -2147483648.0, 2147483647.0)));
}

}  // namespace

drivers::CanopenTpdoPreset TrackEncoderSimulator::preset_for(const TracksOptions& options) {
  drivers::CanopenTpdoPreset p;
  p.counts_per_motor_rev = options.counts_per_motor_rev;
  p.gear_ratio = options.gear_ratio;
  p.sprocket_radius_m = options.sprocket_radius_m;
  p.heartbeat_timeout = Duration::seconds(2.0 * options.heartbeat_period_s);
  return p;
}

TrackEncoderSimulator::TrackEncoderSimulator(const TracksOptions& options, const Trajectory& trajectory,
                                             std::uint16_t stream, Time start, double duration_s, std::uint64_t seed)
    : options_(options),
      preset_(preset_for(options)),
      trajectory_(trajectory),
      stream_(stream),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      period_ns_(Duration::seconds(options.sync_period_s).ns()),
      heartbeat_every_(std::max<std::int64_t>(1, std::llround(options.heartbeat_period_s / options.sync_period_s))),
      random_(seed, kStreamTracks) {
  fill_cycle();
}

void TrackEncoderSimulator::fill_cycle() {
  const std::int64_t t0 = static_cast<std::int64_t>(cycle_) * period_ns_;
  if (t0 >= end_ns_) return;
  const double t = static_cast<double>(t0) * 1e-9;
  const RobotState s = trajectory_.at(t);
  const double m_per_count = drivers::canopen_velocity_m_s_per_count(preset_);  // also m per position count
  drivers::CanFrame sync;
  sync.id = 0x080;
  pending_.push_back({t0, sync});
  const std::array<std::pair<std::uint8_t, std::pair<double, double>>, 2> sides = {
      std::pair{preset_.left_node_id, std::pair{s.left_track_m_s, s.left_track_m}},
      std::pair{preset_.right_node_id, std::pair{s.right_track_m_s, s.right_track_m}}};
  std::int64_t at = t0 + 200000;  // controllers answer ~0.2 ms after SYNC, one after the other
  for (const auto& [node, values] : sides) {
    drivers::CanFrame pdo;
    pdo.id = 0x180U + node;
    pdo.len = 8;
    const double speed = values.first + random_.gaussian(options_.speed_noise_m_s);
    put_i32le(pdo, 0, saturate(values.second / m_per_count));
    put_i32le(pdo, 4, saturate(speed / m_per_count));
    pending_.push_back({at, pdo});
    at += 150000;
  }
  if (static_cast<std::int64_t>(cycle_) % heartbeat_every_ == 0) {
    for (std::uint8_t node : {preset_.left_node_id, preset_.right_node_id}) {
      drivers::CanFrame hb;
      hb.id = 0x700U + node;
      hb.len = 1;
      hb.data[0] = 0x05;
      pending_.push_back({at, hb});
      at += 150000;
    }
  }
  ++cycle_;
}

Time TrackEncoderSimulator::next_time() const {
  return pending_.empty() ? Time::max() : start_ + Duration::nanoseconds(pending_.front().t_ns);
}

void TrackEncoderSimulator::emit_next(const EmitFn& emit) {
  if (pending_.empty()) return;
  const Pending p = pending_.front();
  pending_.pop_front();
  std::array<std::byte, 16> wire{};
  if (drivers::encode_wire_frame(p.frame, wire)) {
    emit(start_ + Duration::nanoseconds(p.t_ns), stream_, wire);
  }
  if (pending_.empty()) fill_cycle();
}

}  // namespace cairn::sim
