#include "cairn/drivers/velodyne/vlp16_room_generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cairn/drivers/velodyne/velodyne_calibration.h"
#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"

namespace cairn::drivers {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kSequenceNs = 55296;
constexpr std::int64_t kLaserNs = 2304;
constexpr std::int64_t kHourUs = 3'600'000'000LL;

// Slab test; returns entry distance (> 0) and the axis of the entry face.
bool hit_box(const RoomBox& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t_hit, int& axis) {
  double t0 = 0.0;
  double t1 = kInf;
  int enter_axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < box.min_m[i] || o[i] > box.max_m[i]) return false;
      continue;
    }
    double a = (box.min_m[i] - o[i]) / d[i];
    double b = (box.max_m[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      enter_axis = i;
    }
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  if (enter_axis < 0) return false;  // origin inside the box
  t_hit = t0;
  axis = enter_axis;
  return true;
}

bool hit_pillar(const RoomPillar& p, double height, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t_hit,
                Eigen::Vector3d& normal) {
  const double ox = o.x() - p.center_m.x();
  const double oy = o.y() - p.center_m.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-12) return false;
  const double b = 2.0 * (ox * d.x() + oy * d.y());
  const double c = ox * ox + oy * oy - p.radius_m * p.radius_m;
  const double disc = b * b - 4 * a * c;
  if (disc < 0 || c < 0) return false;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  if (t <= 0) return false;
  const double z = o.z() + t * d.z();
  if (z < 0 || z > height) return false;
  t_hit = t;
  normal = Eigen::Vector3d(ox + t * d.x(), oy + t * d.y(), 0.0).normalized();
  return true;
}

std::uint32_t us_past_hour(std::int64_t t_ns) {
  std::int64_t us = t_ns / 1000;
  if (t_ns < 0 && t_ns % 1000 != 0) --us;
  std::int64_t r = us % kHourUs;
  if (r < 0) r += kHourUs;
  return static_cast<std::uint32_t>(r);
}

}  // namespace

Eigen::Vector3d Vlp16RoomGenerator::sensor_position(const Vlp16RoomGeneratorOptions& options, double t_s) {
  return options.sensor_start_m + options.sensor_velocity_m_s * t_s;
}

double Vlp16RoomGenerator::sensor_yaw_deg(const Vlp16RoomGeneratorOptions& options, double t_s) {
  return options.sensor_start_yaw_deg + options.sensor_yaw_rate_deg_s * t_s;
}

std::optional<double> Vlp16RoomGenerator::cast_ray(const Vlp16RoomGeneratorOptions& options,
                                                   const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                   std::uint8_t* intensity) {
  double best = kInf;
  double base = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // Room interior: exit distance through the walls, floor and ceiling.
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) continue;
    const double t = d[i] > 0 ? (options.room_size_m[i] - o[i]) / d[i] : -o[i] / d[i];
    if (t > 0 && t < best) {
      best = t;
      normal = Eigen::Vector3d::Unit(i);
      base = i == 2 ? (d[i] > 0 ? 30.0 : 20.0) : 40.0;  // ceiling, floor, walls
    }
  }
  for (const RoomBox& box : options.boxes) {
    double t = 0;
    int axis = 0;
    if (hit_box(box, o, d, t, axis) && t < best) {
      best = t;
      normal = Eigen::Vector3d::Unit(axis);
      base = 120.0;
    }
  }
  for (const RoomPillar& p : options.pillars) {
    double t = 0;
    Eigen::Vector3d n;
    if (hit_pillar(p, options.room_size_m.z(), o, d, t, n) && t < best) {
      best = t;
      normal = n;
      base = 200.0;
    }
  }
  if (!(best <= options.max_range_m)) return std::nullopt;
  if (intensity != nullptr) {
    const double cos_incidence = std::abs(normal.dot(d));
    *intensity = static_cast<std::uint8_t>(std::clamp(std::round(base * (0.3 + 0.7 * cos_incidence)), 1.0, 255.0));
  }
  return best;
}

void Vlp16RoomGenerator::generate(const Vlp16RoomGeneratorOptions& options, const EmitFn& emit) {
  const VelodyneCalibration cal = VelodyneCalibration::builtin(VelodyneModel::kVlp16);
  const double centideg_per_ns = options.rpm / 60.0 * 36000.0 * 1e-9;
  const auto packets = static_cast<std::int64_t>(std::floor(options.duration_s * 1e9 / kPacketPeriodNs));
  const std::int64_t start_ns = options.start_time.ns();
  std::array<double, 16> cos_w{};
  std::array<double, 16> sin_w{};
  for (std::size_t c = 0; c < 16; ++c) {
    cos_w[c] = std::cos(cal.lasers[c].elevation_deg * kDegToRad);
    sin_w[c] = std::sin(cal.lasers[c].elevation_deg * kDegToRad);
  }
  auto block_azimuth = [&](std::int64_t sequence) {
    const double az = options.start_azimuth_deg * 100.0 + centideg_per_ns * static_cast<double>(sequence * kSequenceNs);
    double q = std::fmod(std::round(az), 36000.0);
    if (q < 0) q += 36000.0;
    return static_cast<std::uint16_t>(q);
  };

  std::array<std::byte, 1206> data{};
  std::array<std::byte, 512> position{};
  std::int64_t next_position_s = 0;
  const double max_step = 200.0;  // decoder default corrupt-step limit (2°), in 0.01°
  for (std::int64_t i = 0; i < packets; ++i) {
    const std::int64_t packet_ns = i * kPacketPeriodNs;
    const Time receive_time = Time::from_ns(start_ns + packet_ns + kPacketPeriodNs);
    while (options.position_packets && next_position_s * 1'000'000'000LL <= packet_ns + kPacketPeriodNs) {
      const std::int64_t t = next_position_s * 1'000'000'000LL;
      Vlp16PacketEncoder::encode_position(us_past_hour(start_ns + t), VelodynePpsStatus::kAbsent, {}, position);
      emit(Time::from_ns(start_ns + t), options.position_port, position);
      ++next_position_s;
    }
    Vlp16PacketContents contents;
    contents.timestamp_us_past_hour = us_past_hour(start_ns + packet_ns);
    for (std::size_t b = 0; b < 12; ++b) contents.block_azimuth_centideg[b] = block_azimuth(24 * i + 2 * static_cast<std::int64_t>(b));
    // Azimuth steps exactly as the decoder reconstructs them (§1.6, last block reuses the previous).
    std::array<double, 12> step{};
    for (std::size_t b = 0; b + 1 < 12; ++b) {
      const int d = (contents.block_azimuth_centideg[b + 1] - contents.block_azimuth_centideg[b] + 36000) % 36000;
      step[b] = d;
    }
    step[11] = step[10];
    for (std::size_t b = 0; b < 12; ++b) {
      if (step[b] > max_step) step[b] = 0;
    }
    for (std::size_t b = 0; b < 12; ++b) {
      for (std::size_t s = 0; s < 2; ++s) {
        Vlp16Firing& firing = contents.firings[2 * b + s];
        for (std::size_t c = 0; c < 16; ++c) {
          const std::int64_t t_in_block = static_cast<std::int64_t>(s) * kSequenceNs + static_cast<std::int64_t>(c) * kLaserNs;
          const double t_s = static_cast<double>(packet_ns + static_cast<std::int64_t>(b) * 2 * kSequenceNs + t_in_block) * 1e-9;
          const double az = (contents.block_azimuth_centideg[b] + step[b] * static_cast<double>(t_in_block) / 110592.0) * 0.01 * kDegToRad;
          const double ca = std::cos(az);
          const double sa = std::sin(az);
          const double v = cal.lasers[c].vertical_offset_m;
          const Eigen::Vector3d dir_s(cos_w[c] * ca, -cos_w[c] * sa, sin_w[c]);
          const Eigen::Vector3d origin_s(-v * sin_w[c] * ca, v * sin_w[c] * sa, v * cos_w[c]);
          const double yaw = sensor_yaw_deg(options, t_s) * kDegToRad;
          const double cy = std::cos(yaw);
          const double sy = std::sin(yaw);
          auto rotate = [&](const Eigen::Vector3d& p) {
            return Eigen::Vector3d(cy * p.x() - sy * p.y(), sy * p.x() + cy * p.y(), p.z());
          };
          const Eigen::Vector3d origin_w = sensor_position(options, t_s) + rotate(origin_s);
          std::uint8_t intensity = 0;
          const std::optional<double> range = cast_ray(options, origin_w, rotate(dir_s), &intensity);
          firing.range_m[c] = range ? static_cast<float>(*range) : 0.0F;
          firing.intensity[c] = range ? intensity : 0;
        }
      }
    }
    Vlp16PacketEncoder::encode(contents, data);
    emit(receive_time, options.data_port, data);
  }
}

}  // namespace cairn::drivers
