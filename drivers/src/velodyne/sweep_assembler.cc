#include "cairn/drivers/velodyne/sweep_assembler.h"

#include <cmath>
#include <utility>

namespace cairn::drivers {

SweepAssembler::SweepAssembler(SweepAssemblerOptions options) : options_(std::move(options)) {
  current_.reserve(options_.capacity_points);
  emitting_.reserve(options_.capacity_points);
  current_.frame_id = options_.frame_id;
  emitting_.frame_id = options_.frame_id;
}

void SweepAssembler::add_packet(Time packet_time, std::span<const VelodynePoint> points,
                                const SweepCallback& on_sweep) {
  packet_counted_ = false;
  for (const VelodynePoint& p : points) {
    add_point(packet_time + Duration::nanoseconds(p.time_offset_ns), p, on_sweep);
  }
}

void SweepAssembler::add_point(Time t, const VelodynePoint& p, const SweepCallback& on_sweep) {
  double phase = std::fmod(static_cast<double>(p.azimuth_deg) - options_.cut_azimuth_deg, 360.0);
  if (phase < 0) phase += 360.0;

  if (!current_.empty()) {
    const Duration age = t - current_.frame_time;
    if (options_.cut == SweepAssemblerOptions::Cut::kTimeWindow) {
      if (age >= options_.time_window) emit(on_sweep, true);
    } else if (armed_ && have_previous_ && previous_phase_deg_ - phase > 180.0) {
      emit(on_sweep, false);
      armed_ = false;
    } else if (age >= options_.max_sweep_duration) {
      emit(on_sweep, true);
    }
  }
  if (!armed_ && phase > 90.0 && phase < 270.0) armed_ = true;

  if (have_previous_ && !current_.empty()) {
    double advance = phase - previous_phase_deg_;
    if (advance < -180.0) advance += 360.0;
    if (advance > options_.max_azimuth_gap_deg) {
      ++stats_.gaps;
    } else if (advance > 0) {
      stats_.covered_deg += advance;
    }
  }
  if (current_.empty()) {
    current_.frame_time = t;
    packet_counted_ = false;
  }
  if (!packet_counted_) {
    ++stats_.packets;
    packet_counted_ = true;
  }
  current_.push_back(Eigen::Vector3f(p.x, p.y, p.z), (t - current_.frame_time).ns(), p.intensity, p.ring);
  previous_phase_deg_ = phase;
  have_previous_ = true;
}

void SweepAssembler::emit(const SweepCallback& on_sweep, bool by_time) {
  if (current_.empty()) return;
  std::swap(current_, emitting_);
  current_.clear();
  current_.frame_id = options_.frame_id;
  SweepStats stats = stats_;
  stats.points = emitting_.size();
  stats.cut_by_time = by_time;
  stats_ = SweepStats{};
  packet_counted_ = false;
  ++sweeps_emitted_;
  if (on_sweep) on_sweep(emitting_, stats);
}

void SweepAssembler::flush(const SweepCallback& on_sweep) { emit(on_sweep, false); }

}  // namespace cairn::drivers
