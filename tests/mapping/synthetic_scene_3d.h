#pragma once
// Test support for the 3D global SLAM tests: a 30 m x 20 m x 4 m hall with pillars and boxes of
// different sizes (placed irregularly, so no two places look alike), an idealised 16-ring scanner
// casting into it (with the analytic surface normal of every hit), and a closed elliptic drive through it with a drifting odometry (scale error and
// yaw bias per step, as a lidar-inertial odometry without loop closure would drift).

#include <cmath>
#include <limits>
#include <utility>
#include <numbers>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "../support/box_room.h"
#include "cairn/core/transform.h"

namespace cairn::testing {

struct Hall3d {
  Box interior{{-15.0, -10.0, 0.0}, {15.0, 10.0, 4.0}};
  std::vector<Box> obstacles{
      {{-1.0, -0.5, 0.0}, {-0.4, 0.1, 4.0}},    // pillar inside the loop
      {{1.5, 0.5, 0.0}, {3.0, 1.5, 1.2}},       // crate inside the loop
      {{-3.5, 1.0, 0.0}, {-2.5, 2.2, 0.7}},     // low crate inside the loop
      {{11.0, -8.0, 0.0}, {11.8, -7.2, 4.0}},   // corner pillar
      {{-12.0, 6.0, 0.0}, {-11.2, 6.8, 4.0}},   // corner pillar
      {{10.5, 4.0, 0.0}, {13.0, 6.5, 2.0}},     // cabinet
      {{-13.0, -7.5, 0.0}, {-11.0, -5.0, 1.0}}, // table
      {{-2.0, 8.0, 0.0}, {1.0, 9.5, 1.5}},      // shelf at the north wall
      {{4.0, -8.5, 0.0}, {4.6, -7.9, 4.0}},     // pillar near the south wall
      {{-6.0, -9.5, 0.0}, {-4.0, -8.0, 2.5}},   // tall block at the south wall
      {{5.0, 7.2, 0.0}, {8.0, 9.0, 0.5}},       // low platform
      {{-14.0, -1.0, 0.0}, {-13.0, 2.5, 3.0}},  // block at the west wall
  };

  // First surface along unit direction d from o: distance and the surface normal (facing the ray).
  struct Hit {
    double range_m = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  };
  Hit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const auto [wall_m, wall_axis] = ray_box_face(interior, o, d, false);
    Hit hit{wall_m, Eigen::Vector3d::Zero()};
    int axis = wall_axis;
    for (const Box& b : obstacles) {
      const auto [enter, exit] = ray_box(b, o, d);
      if (enter <= exit && enter > 0.0 && enter < hit.range_m) {
        hit.range_m = enter;
        axis = ray_box_face(b, o, d, true).second;
      }
    }
    hit.normal[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
    return hit;
  }

  // Entry (enter = true) or exit distance of the ray through the box and the axis of that face.
  static std::pair<double, int> ray_box_face(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, bool enter) {
    double best = enter ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      double ta = (b.min[a] - o[a]) / d[a];
      double tb = (b.max[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      if (enter ? ta > best : tb < best) {
        best = enter ? ta : tb;
        axis = a;
      }
    }
    return {best, axis};
  }

  // 16 rings from -20 to +20 deg elevation, one column every azimuth_step_deg: points and their
  // surface normals, in the sensor frame.
  struct Scan {
    std::vector<Eigen::Vector3f> points;
    std::vector<Eigen::Vector3d> normals;
  };
  Scan scan(const Rigid3d& T_world_sensor, double azimuth_step_deg, double max_range_m) const {
    constexpr double kDeg = std::numbers::pi / 180.0;
    Scan out;
    for (int ring = 0; ring < 16; ++ring) {
      const double elevation = (-20.0 + 40.0 * ring / 15.0) * kDeg;
      for (double az = 0.0; az < 360.0; az += azimuth_step_deg) {
        const Eigen::Vector3d d(std::cos(elevation) * std::cos(az * kDeg), std::cos(elevation) * std::sin(az * kDeg),
                                std::sin(elevation));
        const Hit hit = cast(T_world_sensor.translation(), T_world_sensor.rotation() * d);
        if (!(hit.range_m > 0.3 && hit.range_m < max_range_m)) continue;
        out.points.push_back((d * hit.range_m).cast<float>());
        out.normals.push_back(T_world_sensor.rotation().inverse() * hit.normal);
      }
    }
    return out;
  }
};

// Ground-truth poses on an ellipse (semi-axes 8 m x 5 m, sensor 0.6 m above the floor, heading along
// the path), about step_m apart, for `loops` turns (a fraction drives past the start again).
inline std::vector<Rigid3d> elliptic_drive(double step_m, double loops) {
  std::vector<Rigid3d> poses;
  const double a = 8.0;
  const double b = 5.0;
  double theta = -std::numbers::pi / 2.0;
  const double end = theta + loops * 2.0 * std::numbers::pi;
  while (theta <= end) {
    const Eigen::Vector3d p(a * std::cos(theta), b * std::sin(theta), 0.6);
    const Eigen::Vector2d tangent(-a * std::sin(theta), b * std::cos(theta));
    poses.push_back(Rigid3d::from_translation_rpy(p, 0.0, 0.0, std::atan2(tangent.y(), tangent.x())));
    theta += step_m / tangent.norm();
  }
  return poses;
}

// Odometry that integrates every true step with its translation scaled and a constant yaw error added.
inline std::vector<Rigid3d> drifting_odometry(const std::vector<Rigid3d>& truth, double scale, double yaw_bias_rad) {
  std::vector<Rigid3d> out;
  if (truth.empty()) return out;
  out.push_back(truth.front());
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Rigid3d step = truth[i - 1].inverse() * truth[i];
    const Rigid3d drifted(scale * step.translation(),
                          Eigen::Quaterniond(Eigen::AngleAxisd(yaw_bias_rad, Eigen::Vector3d::UnitZ())) * step.rotation());
    out.push_back(out.back() * drifted);
  }
  return out;
}

}  // namespace cairn::testing
