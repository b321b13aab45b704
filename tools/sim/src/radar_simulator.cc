#include "cairn/sim/radar_simulator.h"

#include <cmath>
#include <numbers>

#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"

namespace cairn::sim {
namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kDiffS = 0.005;
}  // namespace

RadarSimulator::RadarSimulator(const RadarOptions& options, const World& world, const Trajectory& trajectory,
                               const Rigid3d& T_base_radar, std::uint16_t stream, std::uint32_t baud_rate, Time start,
                               double duration_s, std::uint64_t seed)
    : options_(options),
      world_(world),
      trajectory_(trajectory),
      T_base_radar_(T_base_radar),
      stream_(stream),
      baud_rate_(baud_rate == 0 ? 921600 : baud_rate),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamRadar) {}

std::int64_t RadarSimulator::frame_ns(std::uint64_t k) const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / options_.rate_hz));
}

Time RadarSimulator::next_time() const {
  const std::int64_t t = frame_ns(index_);
  // Frame processing (~5 ms) plus a typical frame's UART time.
  return t < end_ns_ ? start_ + Duration::nanoseconds(t + 5'000'000) : Time::max();
}

void RadarSimulator::emit_next(const EmitFn& emit) {
  const std::int64_t t_ns = frame_ns(index_);
  if (t_ns >= end_ns_) return;
  const double t = static_cast<double>(t_ns) * 1e-9;
  const Rigid3d T_world_radar = trajectory_.pose(t) * T_base_radar_;
  const Eigen::Vector3d velocity = ((trajectory_.pose(t + kDiffS) * T_base_radar_).translation() -
                                    (trajectory_.pose(t - kDiffS) * T_base_radar_).translation()) /
                                   (2.0 * kDiffS);
  const Eigen::Matrix3d R = T_world_radar.rotation().toRotationMatrix();
  drivers::TiMmwaveFrameContent content;
  content.frame_number = static_cast<std::uint32_t>(index_ + 1);
  content.time_cpu_cycles = static_cast<std::uint32_t>(static_cast<std::uint64_t>(t_ns / 5) & 0xFFFFFFFFULL);
  for (int e = 0; e < options_.elevation_rays; ++e) {
    const double el = options_.elevation_rays == 1
                          ? 0.0
                          : (-0.5 + static_cast<double>(e) / (options_.elevation_rays - 1)) * options_.fov_elevation_deg;
    for (int a = 0; a < options_.azimuth_rays; ++a) {
      const double az = options_.azimuth_rays == 1
                            ? 0.0
                            : (-0.5 + static_cast<double>(a) / (options_.azimuth_rays - 1)) * options_.fov_azimuth_deg;
      const Eigen::Vector3d dir_ros(std::cos(el * kDegToRad) * std::cos(az * kDegToRad),
                                    std::cos(el * kDegToRad) * std::sin(az * kDegToRad), std::sin(el * kDegToRad));
      const Eigen::Vector3d dir = R * dir_ros;
      const auto hit = world_.cast(T_world_radar.translation(), dir, options_.max_range_m, 0.1);
      if (!hit) continue;
      if (random_.uniform() >= options_.detection_probability) continue;
      if (content.detections.size() >= options_.max_detections) continue;
      Eigen::Vector3d p = dir_ros * hit->distance_m;
      for (int i = 0; i < 3; ++i) p[i] += random_.gaussian(options_.position_noise_m);
      RadarDetection d;
      d.position_m = Eigen::Vector3f(static_cast<float>(-p.y()), static_cast<float>(p.x()), static_cast<float>(p.z()));
      d.doppler_m_s = static_cast<float>(-velocity.dot(dir) + random_.gaussian(0.02));
      const double reflectivity = world_.materials()[hit->material].reflectivity;
      d.snr_db = static_cast<float>(std::max(3.0, 40.0 + 10.0 * reflectivity - 20.0 * std::log10(hit->distance_m + 0.5)));
      d.noise_db = 20.0F;
      content.detections.push_back(d);
    }
  }
  frame_.clear();
  drivers::encode_ti_mmwave_frame(content, frame_);
  emit(start_ + Duration::nanoseconds(t_ns + 5'000'000), stream_, frame_);
  ++index_;
}

}  // namespace cairn::sim
