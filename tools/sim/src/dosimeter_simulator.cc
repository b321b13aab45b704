#include "cairn/sim/dosimeter_simulator.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"

namespace cairn::sim {
namespace {
constexpr std::int64_t kIntervalNs = 5'000'000'000;  // the bGeigie writes a line every 5 s
constexpr double kMinimumDistanceM = 0.1;
constexpr int kMaxCrossings = 64;
constexpr double kLineBytes = 90.0;  // a typical Nano line, for the transfer time
}  // namespace

double solid_path_m(const World& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  const double length = d.norm();
  if (!(length > 0.0)) return 0.0;
  const Eigen::Vector3d direction = d / length;
  double inside_m = 0.0;
  double t = 0.0;
  double entered_at = 0.0;
  bool inside = false;
  for (int k = 0; k < kMaxCrossings; ++k) {
    const auto hit = world.cast(from, direction, length, t + 1e-6);
    if (!hit) break;
    t = hit->distance_m;
    if (inside) {
      inside_m += t - entered_at;
    } else {
      entered_at = t;
    }
    inside = !inside;
  }
  if (inside) inside_m += length - entered_at;
  return inside_m;
}

double expected_dose_rate_usv_h(const DosimeterOptions& o, const World& world, const Eigen::Vector3d& position) {
  double rate = o.background_usv_h;
  for (const RadiationSource& s : o.sources) {
    const double r = std::max((s.position_m - position).norm(), kMinimumDistanceM);
    const double through = o.attenuation_per_m > 0.0 ? solid_path_m(world, position, s.position_m) : 0.0;
    rate += s.dose_rate_usv_h_at_1m / (r * r) * std::exp(-o.attenuation_per_m * through);
  }
  return rate;
}

DosimeterSimulator::DosimeterSimulator(const DosimeterOptions& options, const World& world, const Trajectory& trajectory,
                                       const Rigid3d& T_base_dosimeter, std::uint16_t stream, std::uint32_t baud_rate,
                                       Time start, double duration_s, std::uint64_t seed)
    : options_(options),
      world_(world),
      trajectory_(trajectory),
      T_base_dosimeter_(T_base_dosimeter),
      stream_(stream),
      baud_rate_(baud_rate == 0 ? 9600 : baud_rate),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamDosimeter) {}

std::int64_t DosimeterSimulator::receive_ns(std::uint64_t k) const {
  // The line for interval k is written at its end, then takes its UART time (10 bits per byte).
  return static_cast<std::int64_t>(k + 1) * kIntervalNs +
         static_cast<std::int64_t>(std::llround(kLineBytes * 10.0 / baud_rate_ * 1e9));
}

Time DosimeterSimulator::next_time() const {
  const std::int64_t t = receive_ns(index_);
  return t < end_ns_ ? start_ + Duration::nanoseconds(t) : Time::max();
}

std::uint32_t DosimeterSimulator::poisson(double mean) {
  if (!(mean > 0.0)) return 0;
  if (mean > 30.0) {  // normal approximation: Knuth's product needs ~mean uniforms
    return static_cast<std::uint32_t>(std::max(0.0, std::round(mean + std::sqrt(mean) * random_.gaussian())));
  }
  const double limit = std::exp(-mean);
  std::uint32_t k = 0;
  for (double p = random_.uniform(); p > limit; p *= random_.uniform()) ++k;
  return k;
}

void DosimeterSimulator::emit_next(const EmitFn& emit) {
  const std::int64_t t_ns = receive_ns(index_);
  if (t_ns >= end_ns_) return;
  // Mean count over the interval from its midpoint's position (the robot moves ~2 m in 5 s).
  const double mid_s = (static_cast<double>(index_) + 0.5) * static_cast<double>(kIntervalNs) * 1e-9;
  const Eigen::Vector3d at = (trajectory_.pose(mid_s) * T_base_dosimeter_).translation();
  const double rate = expected_dose_rate_usv_h(options_, world_, at);
  const std::uint32_t counts = poisson(rate * options_.cpm_per_usv_h / 12.0);
  window_[index_ % window_.size()] = counts;
  total_counts_ += counts;
  ++index_;
  drivers::BgeigieReading r;
  r.model = 'N';
  r.device_id = options_.device_id;
  const std::int64_t written_ns = start_.ns() + static_cast<std::int64_t>(index_) * kIntervalNs;
  r.time = Time::from_ns(written_ns - written_ns % 1'000'000'000);
  r.counts_in_5_s = counts;
  r.total_counts = total_counts_;
  r.counts_valid = index_ >= window_.size();
  for (const std::uint32_t c : window_) r.counts_per_minute += c;
  r.position.valid = false;  // indoors: no GPS fix
  line_.clear();
  if (!drivers::append_bgeigie_line(r, line_)) return;
  emit(start_ + Duration::nanoseconds(t_ns), stream_,
       std::as_bytes(std::span<const char>(line_.data(), line_.size())));
}

}  // namespace cairn::sim
