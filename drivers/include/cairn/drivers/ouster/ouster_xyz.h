#pragma once
// Range → XYZ for Ouster scans with the SDK formula (protocols.md §2.5): for measurement id m, row i,
// raw range r (mm), θ_enc = 2π(1 − m/W), θ_az = −2π·az_i/360, φ = 2π·alt_i/360, n = beam_to_lidar[0][3],
// n_z = beam_to_lidar[2][3], d = √(n² + n_z²):
//   lidar frame: x = (r − d)cos(θ_enc+θ_az)cosφ + n cosθ_enc, y = (r − d)sin(θ_enc+θ_az)cosφ + n sinθ_enc,
//                z = (r − d)sinφ + n_z
//   sensor frame: R·p + t with lidar_to_sensor_transform (t in mm); result in metres.
// Precomputed per pixel as xyz = r·direction + offset (one multiply-add per axis). The sensor frame
// of Ouster is x forward (away from the connector), y left, z up — ROS axes. r = 0 means no return.
// Immutable after construction: project() may run on several threads.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/drivers/ouster/ouster_metadata.h"

namespace cairn::drivers {

class OusterXyzLut {
 public:
  // `metadata` as parse_ouster_metadata() returns it (H angles each, W ≥ 1).
  explicit OusterXyzLut(const OusterMetadata& metadata);

  int width() const { return width_; }
  int height() const { return height_; }
  // Sensor-frame point in metres of pixel (row, measurement id) at raw range `range_mm`.
  std::array<float, 3> point(int row, int measurement_id, std::uint32_t range_mm) const {
    const std::size_t i = index(row, measurement_id);
    const float r = static_cast<float>(range_mm);
    return {r * direction_[3 * i] + offset_[3 * i], r * direction_[3 * i + 1] + offset_[3 * i + 1],
            r * direction_[3 * i + 2] + offset_[3 * i + 2]};
  }
  // The same in double precision, computed directly from the formula (reference for tests).
  std::array<double, 3> point_exact(int row, int measurement_id, double range_mm) const;

  // xyz for a whole staggered H×W range image (row-major, mm), written as 3·H·W floats (x,y,z per
  // pixel, same order); pixels with range 0 get (0,0,0). Does nothing when a span is too small.
  void project(std::span<const std::uint32_t> range_mm, std::span<float> xyz_m) const;

 private:
  std::size_t index(int row, int m) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(m);
  }
  int width_ = 0;
  int height_ = 0;
  std::vector<double> altitude_deg_;
  std::vector<double> azimuth_deg_;
  double n_mm_ = 0;
  double nz_mm_ = 0;
  std::array<double, 16> lidar_to_sensor_{};
  std::vector<float> direction_;  // per pixel, sensor frame, metres per mm of range
  std::vector<float> offset_;     // per pixel, sensor frame, metres
};

}  // namespace cairn::drivers
