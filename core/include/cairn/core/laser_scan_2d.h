#pragma once
// One planar laser scan: beams at evenly spaced angles in the sensor frame (x forward, y left, angles
// counter-clockwise from x), one range per beam. A range outside [range_min_m, range_max_m) is "no
// return" (CARMEN writes the scanner's maximum reading, e.g. 81.91 m, for those). Plain value type.

#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/time.h"

namespace cairn {

struct LaserScan2d {
  Time stamp;                         // time of the scan as the source wrote it
  double angle_min_rad = 0.0;         // angle of beam 0 in the sensor frame
  double angle_increment_rad = 0.0;   // angle from beam i to beam i + 1
  float range_min_m = 0.0F;           // shorter readings are rejected as invalid
  float range_max_m = INFINITY;       // readings at or above this are "no return"
  std::vector<float> ranges_m;        // one per beam, in beam order

  std::size_t size() const { return ranges_m.size(); }
  double angle_rad(std::size_t beam) const { return angle_min_rad + angle_increment_rad * static_cast<double>(beam); }
  bool is_valid(std::size_t beam) const {
    const float r = ranges_m[beam];
    return std::isfinite(r) && r >= range_min_m && r < range_max_m;
  }
  // End point of a beam in the sensor frame (meaningful only for a valid beam).
  Eigen::Vector2d point_in_sensor(std::size_t beam) const {
    const double a = angle_rad(beam);
    const double r = ranges_m[beam];
    return {r * std::cos(a), r * std::sin(a)};
  }
};

}  // namespace cairn
