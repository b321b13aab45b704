#include "cairn/sim/vlp16_simulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cairn/drivers/velodyne/velodyne_packet_layout.h"
#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"

namespace cairn::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
namespace L = drivers::velodyne_layout;

std::uint32_t us_past_hour(std::int64_t ns) {
  const std::int64_t us = ns / 1000;
  return static_cast<std::uint32_t>(((us % L::kMicrosecondsPerHour) + L::kMicrosecondsPerHour) %
                                    L::kMicrosecondsPerHour);
}

}  // namespace

Vlp16Simulator::Vlp16Simulator(const Vlp16Options& options, const World& world, const Trajectory& trajectory,
                               MountModel mount, Vlp16Streams streams, Time start, double duration_s,
                               std::uint64_t seed)
    : options_(options),
      world_(world),
      trajectory_(trajectory),
      mount_(std::move(mount)),
      streams_(streams),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamVlp16),
      calibration_(drivers::VelodyneCalibration::builtin(drivers::VelodyneModel::kVlp16)) {
  for (std::size_t c = 0; c < 16; ++c) {
    sin_elevation_[c] = std::sin(calibration_.lasers[c].elevation_deg * kDegToRad);
    cos_elevation_[c] = std::cos(calibration_.lasers[c].elevation_deg * kDegToRad);
  }
}

Time Vlp16Simulator::next_time() const {
  const std::int64_t first = static_cast<std::int64_t>(packet_index_) * kPacketNs;
  const std::int64_t data = first < end_ns_ ? first + kPacketNs : INT64_MAX;
  const std::int64_t position = streams_.position && next_position_ns_ < end_ns_ ? next_position_ns_ : INT64_MAX;
  const std::int64_t next = std::min(data, position);
  return next == INT64_MAX ? Time::max() : start_ + Duration::nanoseconds(next);
}

void Vlp16Simulator::emit_next(const EmitFn& emit) {
  const std::int64_t first = static_cast<std::int64_t>(packet_index_) * kPacketNs;
  const std::int64_t data = first < end_ns_ ? first + kPacketNs : INT64_MAX;
  if (streams_.position && next_position_ns_ < end_ns_ && next_position_ns_ <= data) {
    drivers::Vlp16PacketEncoder::encode_position(us_past_hour(start_.ns() + next_position_ns_),
                                                 drivers::VelodynePpsStatus::kAbsent, "", position_);
    emit(start_ + Duration::nanoseconds(next_position_ns_), *streams_.position, position_);
    next_position_ns_ += 1'000'000'000;
    return;
  }
  if (data == INT64_MAX) return;
  build_packet(first);
  emit(start_ + Duration::nanoseconds(data), streams_.data, packet_);
  ++packet_index_;
}

void Vlp16Simulator::build_packet(std::int64_t first_firing_ns) {
  drivers::Vlp16PacketContents contents;
  contents.timestamp_us_past_hour = us_past_hour(start_.ns() + first_firing_ns);
  const double deg_per_ns = options_.rpm / 60.0 * 360.0 * 1e-9;
  for (std::size_t b = 0; b < L::kBlocks; ++b) {
    const double t_ns = static_cast<double>(first_firing_ns + static_cast<std::int64_t>(2 * b) * kSequenceNs);
    const double az = std::fmod(options_.start_azimuth_deg + deg_per_ns * t_ns, 360.0);
    contents.block_azimuth_centideg[b] = static_cast<std::uint16_t>(std::lround(az * 100.0) % L::kAzimuthUnits);
  }
  // Azimuth steps as the decoder computes them (§1.6): next block minus this one, last block reuses.
  std::array<double, L::kBlocks> step{};
  for (std::size_t b = 0; b + 1 < L::kBlocks; ++b) {
    step[b] = (contents.block_azimuth_centideg[b + 1] - contents.block_azimuth_centideg[b] + L::kAzimuthUnits) %
              L::kAzimuthUnits;
  }
  step[L::kBlocks - 1] = step[L::kBlocks - 2];
  const double block_ns = 2.0 * kSequenceNs;
  for (std::size_t f = 0; f < 24; ++f) {
    const std::size_t b = f / 2;
    const std::size_t s = f % 2;
    const std::int64_t firing_ns = first_firing_ns + static_cast<std::int64_t>(f) * kSequenceNs;
    const double t_s = static_cast<double>(firing_ns) * 1e-9;
    const Rigid3d T_world_sensor = trajectory_.pose(t_s) * mount_.T_base_sensor(t_s);
    const Eigen::Matrix3d R = T_world_sensor.rotation().toRotationMatrix();
    drivers::Vlp16Firing& firing = contents.firings[f];
    for (std::size_t c = 0; c < 16; ++c) {
      const double t_in_block = static_cast<double>(static_cast<std::int64_t>(s) * kSequenceNs +
                                                    static_cast<std::int64_t>(c) * kLaserNs);
      double az_c = contents.block_azimuth_centideg[b] + step[b] * t_in_block / block_ns;
      if (az_c >= 36000.0) az_c -= 36000.0;
      const double alpha = az_c * 0.01 * kDegToRad;
      const double ca = std::cos(alpha);
      const double sa = std::sin(alpha);
      const double ce = cos_elevation_[c];
      const double se = sin_elevation_[c];
      const double v = calibration_.lasers[c].vertical_offset_m;
      const Eigen::Vector3d dir_s(ce * ca, -ce * sa, se);
      const Eigen::Vector3d origin_s(-v * se * ca, v * se * sa, v * ce);
      const Eigen::Vector3d origin = T_world_sensor * origin_s;
      const Eigen::Vector3d dir = R * dir_s;
      const auto hit = world_.cast(origin, dir, options_.max_range_m);
      const double length = hit ? hit->distance_m : options_.max_range_m;
      double range = 0.0;
      double intensity = 0.0;
      bool returned = hit.has_value();
      double transmission = 1.0;
      if (!world_.fog().empty()) {
        const World::FogPath fog = world_.fog_path(origin, dir, length, t_s);
        if (fog.optical_depth > 0.0) {
          transmission = std::exp(-2.0 * fog.optical_depth);
          if (random_.uniform() >= transmission) {
            returned = false;
            if (random_.uniform() < options_.fog_backscatter) {
              const double span = std::max(1e-3, std::min(fog.first_exit_m, length) - fog.first_entry_m);
              range = fog.first_entry_m + span * random_.uniform();
              intensity = 2.0 + 6.0 * random_.uniform();
            }
          }
        }
      }
      if (returned) {
        const double reflectivity = world_.materials()[hit->material].reflectivity;
        const double incidence = std::abs(hit->normal.dot(dir));
        range = hit->distance_m + random_.gaussian(options_.range_noise_m);
        intensity = 100.0 * reflectivity * (0.3 + 0.7 * incidence) * transmission;
      }
      firing.range_m[c] = static_cast<float>(range);
      firing.intensity[c] = static_cast<std::uint8_t>(std::clamp(std::lround(intensity), 0L, 255L));
    }
  }
  drivers::Vlp16PacketEncoder::encode(contents, packet_);
}

}  // namespace cairn::sim
