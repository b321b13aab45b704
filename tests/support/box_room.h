#pragma once
// Test support: an analytic indoor scene of axis-aligned boxes and an idealised multi-beam scanner
// casting into it, for registration and odometry tests that need exact ground truth.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/time.h"
#include "cairn/core/transform.h"

namespace cairn::testing {

struct Box {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
};

// Slab test: [t_enter, t_exit] of the ray inside the box (t_enter > t_exit: miss).
inline std::pair<double, double> ray_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d[a];
    double ta = (b.min[a] - o[a]) * inv;
    double tb = (b.max[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

// A 8 m x 6 m x 3 m room with a pillar, a low crate and a table-high block: constrains all six DOF.
struct BoxRoom {
  Box interior{{-4.0, -3.0, 0.0}, {4.0, 3.0, 3.0}};
  std::vector<Box> obstacles{{{1.0, 0.5, 0.0}, {1.6, 1.1, 3.0}},
                             {{-2.5, -2.0, 0.0}, {-1.5, -1.2, 0.8}},
                             {{-1.0, 1.8, 0.0}, {0.4, 3.0, 1.1}}};

  // Distance along unit direction d from o to the first surface.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t = ray_box(interior, o, d).second;
    for (const Box& b : obstacles) {
      const auto [enter, exit] = ray_box(b, o, d);
      if (enter <= exit && enter > 0.0) t = std::min(t, enter);
    }
    return t;
  }

  // Unit beam direction of a 32-ring scanner (+-25 deg) at ring and azimuth, sensor frame.
  static Eigen::Vector3d beam(int ring, double azimuth_deg) {
    constexpr double kDeg = std::numbers::pi / 180.0;
    const double el = (-25.0 + 50.0 * ring / 31.0) * kDeg;
    return {std::cos(el) * std::cos(azimuth_deg * kDeg), std::cos(el) * std::sin(azimuth_deg * kDeg), std::sin(el)};
  }

  // One full turn of the scanner from a fixed pose; points in the sensor frame.
  std::vector<Eigen::Vector3d> scan(const Rigid3d& T_world_sensor, double azimuth_step_deg) const {
    std::vector<Eigen::Vector3d> points;
    for (int ring = 0; ring < 32; ++ring) {
      for (double az = 0.0; az < 360.0; az += azimuth_step_deg) {
        const Eigen::Vector3d d = beam(ring, az);
        const double t = cast(T_world_sensor.translation(), T_world_sensor.rotation() * d);
        if (t > 0.3 && t < 30.0) points.push_back(d * t);
      }
    }
    return points;
  }
};

// One scanner turn of `duration_ns` starting at `start` while the scanner moves: each 1-degree column
// of beams fires at its own time from the pose at that time (T_world_sensor). Points in the sensor
// frame at their firing time, with their time offsets from `start`.
struct MovingSweep {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::int64_t> offsets_ns;
};

inline MovingSweep scan_while_moving(const BoxRoom& room, Time start, std::int64_t duration_ns,
                                     const std::function<Rigid3d(Time)>& pose_at) {
  MovingSweep sweep;
  for (double az = 0.0; az < 360.0; az += 1.0) {
    const auto offset = static_cast<std::int64_t>(az / 360.0 * static_cast<double>(duration_ns));
    const Rigid3d pose = pose_at(start + Duration::nanoseconds(offset));
    for (int ring = 0; ring < 32; ++ring) {
      const Eigen::Vector3d d = BoxRoom::beam(ring, az);
      const double range = room.cast(pose.translation(), pose.rotation() * d);
      if (!(range > 0.3 && range < 30.0)) continue;
      sweep.points.push_back((d * range).cast<float>());
      sweep.offsets_ns.push_back(offset);
    }
  }
  return sweep;
}

}  // namespace cairn::testing
