#include "cairn/sim/gpio_index_simulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cairn/drivers/gpio/gpio_edge_record.h"

namespace cairn::sim {

GpioIndexSimulator::GpioIndexSimulator(const daemon::SourceOptions& index_source, MountModel mount,
                                       std::uint16_t stream, Time start, double duration_s, double jitter_s,
                                       std::uint64_t seed)
    : name_(index_source.name),
      mount_(std::move(mount)),
      stream_(stream),
      start_(start),
      duration_s_(duration_s),
      jitter_s_(jitter_s),
      line_(index_source.gpio.line),
      direction_(index_source.gpio.edge == "falling" ? GpioEdge::Direction::kFalling : GpioEdge::Direction::kRising),
      random_(seed, kStreamGpioIndex) {
  if (!mount_.actuated()) throw std::invalid_argument("index pulse simulator: the mount is not actuated");
  // The first pulse is the first θ = 2πk at or after t = 0.
  turn_ = static_cast<std::int64_t>(std::ceil(mount_.angle_rad(0.0) / (2.0 * std::numbers::pi)));
  advance();
}

void GpioIndexSimulator::advance() {
  crossing_s_ = mount_.time_at_angle(2.0 * std::numbers::pi * static_cast<double>(turn_));
  ++turn_;
  if (crossing_s_ > duration_s_) {
    done_ = true;
    return;
  }
  const double jitter = std::clamp(random_.gaussian(jitter_s_), -4.0 * jitter_s_, 4.0 * jitter_s_);
  const double read_latency_s = 50e-6 + 50e-6 * random_.uniform();
  event_time_ = start_ + Duration::seconds(crossing_s_ + jitter);
  receive_time_ = event_time_ + Duration::seconds(read_latency_s);
}

Time GpioIndexSimulator::next_time() const { return done_ ? Time::max() : receive_time_; }

void GpioIndexSimulator::emit_next(const EmitFn& emit) {
  if (done_) return;
  drivers::GpioEdgeRecord record;
  record.edge.event_time = event_time_;
  record.edge.receive_time = receive_time_;
  record.edge.line = line_;
  record.edge.direction = direction_;
  const auto written = drivers::encode_gpio_edge_record(record, record_);
  if (!written) throw std::logic_error("GPIO edge record: " + written.error().message);
  emit(receive_time_, stream_, std::span<const std::byte>(record_.data(), *written));
  advance();
}

}  // namespace cairn::sim
