#pragma once
// Accumulates decoded Velodyne points into sweeps (one rotation, or a fixed time window) and emits
// them as cairn::PointCloud with frame_time = time of the sweep's first point and per-point offsets.
//
// Azimuth cut: a sweep ends where the point azimuth, measured from `cut_azimuth_deg`, wraps (drops by
// more than 180°). After a cut the next one is armed only once the azimuth has passed 90°, so points
// of lasers with azimuth offsets (VLP-32C ±4.2°) that straddle the cut never cause a second cut.
// Packet loss: a jump of more than `max_azimuth_gap_deg` between consecutive points is counted as a
// gap; a loss that skips the cut still cuts (the wrap is still seen), and a sweep longer than
// `max_sweep_duration` is cut by time. Dual-return points share time and azimuth, so both returns of
// a firing land in the same sweep.
// Allocation: two clouds of `capacity_points` are reserved up front; a sweep larger than that grows.
// Not thread-safe; one instance per sensor stream.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "cairn/core/point_cloud.h"
#include "cairn/core/time.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"

namespace cairn::drivers {

struct SweepAssemblerOptions {
  enum class Cut : std::uint8_t { kAzimuth, kTimeWindow };
  Cut cut = Cut::kAzimuth;
  double cut_azimuth_deg = 0.0;                              // azimuth crossing that ends a sweep
  Duration time_window = Duration::milliseconds(100);         // sweep length for Cut::kTimeWindow
  Duration max_sweep_duration = Duration::milliseconds(250);  // safety cut for kAzimuth (lost cut)
  double max_azimuth_gap_deg = 2.0;                           // larger jumps count as a gap
  std::size_t capacity_points = 65536;                        // preallocated per cloud
  std::string frame_id = "lidar";
};

struct SweepStats {
  std::size_t points = 0;
  std::size_t packets = 0;      // packets that contributed at least one point
  std::size_t gaps = 0;         // azimuth jumps > max_azimuth_gap_deg inside the sweep
  double covered_deg = 0.0;     // sum of azimuth advance between consecutive points, gaps excluded
  bool cut_by_time = false;     // ended by the time window / max duration rather than the azimuth
};

class SweepAssembler {
 public:
  using SweepCallback = std::function<void(const PointCloud& cloud, const SweepStats& stats)>;

  explicit SweepAssembler(SweepAssemblerOptions options = {});

  // Adds the points decoded from one packet whose timestamp is `packet_time` (point time =
  // packet_time + time_offset_ns). Calls `on_sweep` for every sweep completed by these points; the
  // cloud reference is valid only during the call.
  void add_packet(Time packet_time, std::span<const VelodynePoint> points, const SweepCallback& on_sweep);
  // Emits the partial sweep, if any.
  void flush(const SweepCallback& on_sweep);

  std::size_t pending_points() const { return current_.size(); }
  std::size_t sweeps_emitted() const { return sweeps_emitted_; }

 private:
  void add_point(Time t, const VelodynePoint& p, const SweepCallback& on_sweep);
  void emit(const SweepCallback& on_sweep, bool by_time);

  SweepAssemblerOptions options_;
  PointCloud current_;
  PointCloud emitting_;
  SweepStats stats_;
  bool have_previous_ = false;
  double previous_phase_deg_ = 0.0;
  bool armed_ = true;
  bool packet_counted_ = false;
  std::size_t sweeps_emitted_ = 0;
};

}  // namespace cairn::drivers
