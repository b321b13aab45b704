#include "cairn/drivers/ouster/ouster_xyz.h"

#include <cmath>
#include <numbers>

namespace cairn::drivers {
namespace {

struct Parts {
  std::array<double, 3> direction;  // lidar frame, unit
  std::array<double, 3> offset;     // lidar frame, mm
};

Parts lidar_parts(double alt_deg, double az_deg, int m, int w, double n, double nz) {
  const double two_pi = 2.0 * std::numbers::pi;
  const double theta_enc = two_pi * (1.0 - static_cast<double>(m) / static_cast<double>(w));
  const double theta_az = -two_pi * az_deg / 360.0;
  const double phi = two_pi * alt_deg / 360.0;
  const double d = std::sqrt(n * n + nz * nz);
  Parts p;
  p.direction = {std::cos(theta_enc + theta_az) * std::cos(phi), std::sin(theta_enc + theta_az) * std::cos(phi),
                 std::sin(phi)};
  p.offset = {n * std::cos(theta_enc) - d * p.direction[0], n * std::sin(theta_enc) - d * p.direction[1],
              nz - d * p.direction[2]};
  return p;
}

std::array<double, 3> rotate(const std::array<double, 16>& t, const std::array<double, 3>& v) {
  return {t[0] * v[0] + t[1] * v[1] + t[2] * v[2], t[4] * v[0] + t[5] * v[1] + t[6] * v[2],
          t[8] * v[0] + t[9] * v[1] + t[10] * v[2]};
}

}  // namespace

OusterXyzLut::OusterXyzLut(const OusterMetadata& md)
    : width_(md.columns_per_frame),
      height_(md.pixels_per_column),
      altitude_deg_(md.beam_altitude_angles_deg),
      azimuth_deg_(md.beam_azimuth_angles_deg),
      n_mm_(md.beam_to_lidar_transform[3]),
      nz_mm_(md.beam_to_lidar_transform[11]),
      lidar_to_sensor_(md.lidar_to_sensor_transform) {
  const std::size_t count = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  direction_.resize(3 * count);
  offset_.resize(3 * count);
  const std::array<double, 3> t = {lidar_to_sensor_[3], lidar_to_sensor_[7], lidar_to_sensor_[11]};
  for (int row = 0; row < height_; ++row) {
    for (int m = 0; m < width_; ++m) {
      const Parts p = lidar_parts(altitude_deg_[static_cast<std::size_t>(row)], azimuth_deg_[static_cast<std::size_t>(row)],
                                  m, width_, n_mm_, nz_mm_);
      const auto dir = rotate(lidar_to_sensor_, p.direction);
      const auto off = rotate(lidar_to_sensor_, p.offset);
      const std::size_t i = index(row, m);
      for (std::size_t k = 0; k < 3; ++k) {
        direction_[3 * i + k] = static_cast<float>(dir[k] * 1e-3);
        offset_[3 * i + k] = static_cast<float>((off[k] + t[k]) * 1e-3);
      }
    }
  }
}

std::array<double, 3> OusterXyzLut::point_exact(int row, int measurement_id, double range_mm) const {
  const double alt = altitude_deg_[static_cast<std::size_t>(row)];
  const double az = azimuth_deg_[static_cast<std::size_t>(row)];
  const double two_pi = 2.0 * std::numbers::pi;
  const double theta_enc = two_pi * (1.0 - static_cast<double>(measurement_id) / static_cast<double>(width_));
  const double theta_az = -two_pi * az / 360.0;
  const double phi = two_pi * alt / 360.0;
  const double d = std::sqrt(n_mm_ * n_mm_ + nz_mm_ * nz_mm_);
  const std::array<double, 3> lidar = {
      (range_mm - d) * std::cos(theta_enc + theta_az) * std::cos(phi) + n_mm_ * std::cos(theta_enc),
      (range_mm - d) * std::sin(theta_enc + theta_az) * std::cos(phi) + n_mm_ * std::sin(theta_enc),
      (range_mm - d) * std::sin(phi) + nz_mm_};
  const auto r = rotate(lidar_to_sensor_, lidar);
  return {(r[0] + lidar_to_sensor_[3]) * 1e-3, (r[1] + lidar_to_sensor_[7]) * 1e-3, (r[2] + lidar_to_sensor_[11]) * 1e-3};
}

void OusterXyzLut::project(std::span<const std::uint32_t> range_mm, std::span<float> xyz_m) const {
  const std::size_t count = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  if (range_mm.size() < count || xyz_m.size() < 3 * count) return;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t r = range_mm[i];
    if (r == 0) {
      xyz_m[3 * i] = xyz_m[3 * i + 1] = xyz_m[3 * i + 2] = 0.0F;
      continue;
    }
    const float rf = static_cast<float>(r);
    for (std::size_t k = 0; k < 3; ++k) xyz_m[3 * i + k] = rf * direction_[3 * i + k] + offset_[3 * i + k];
  }
}

}  // namespace cairn::drivers
