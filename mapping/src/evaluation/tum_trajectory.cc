#include "cairn/mapping/evaluation/tum_trajectory.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "numeric_text_lines.h"

namespace cairn::mapping {

Result<Trajectory3d> parse_tum_trajectory(std::string_view text) {
  Trajectory3d out;
  Result<void> parsed = detail::for_each_numeric_line(
      text, 8, "t x y z qx qy qz qw", [&](std::size_t line_number, std::span<const double> v) -> Result<void> {
        if (std::fabs(v[0]) > 9.0e9) return Error{detail::at_line(line_number, "timestamp out of range")};
        Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        if (q.norm() < 1e-6) return Error{detail::at_line(line_number, "quaternion has zero norm")};
        q.normalize();
        out.push_back({Time::from_seconds(v[0]), Rigid3d({v[1], v[2], v[3]}, q)});
        return {};
      });
  if (!parsed.ok()) return parsed.error();
  return out;
}

Result<Trajectory3d> read_tum_trajectory_file(const std::string& path) {
  std::string text;
  if (Result<void> r = detail::read_text_file(path, "trajectory file", text); !r.ok()) return r.error();
  Result<Trajectory3d> parsed = parse_tum_trajectory(text);
  if (!parsed) return Error{path + ": " + parsed.error().message};
  return parsed;
}

std::string format_tum_trajectory(const Trajectory3d& trajectory) {
  std::string out;
  std::array<char, 256> line{};
  for (const StampedPose3d& p : trajectory) {
    const Eigen::Vector3d& t = p.T_world_sensor.translation();
    const Eigen::Quaterniond& q = p.T_world_sensor.rotation();
    const int n = std::snprintf(line.data(), line.size(), "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
                                p.stamp.to_seconds(), t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    if (n > 0) out.append(line.data(), static_cast<std::size_t>(n));
  }
  return out;
}

Result<void> write_tum_trajectory_file(const std::string& path, const Trajectory3d& trajectory) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{"cannot write trajectory file '" + path + "'"};
  out << format_tum_trajectory(trajectory);
  out.close();
  if (!out) return Error{"write to '" + path + "' failed"};
  return {};
}

double yaw_of(const Eigen::Quaterniond& rotation) {
  const Eigen::Vector3d x = rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Trajectory3d to_trajectory_3d(const Trajectory2d& trajectory) {
  Trajectory3d out;
  out.reserve(trajectory.size());
  for (const StampedPose2d& p : trajectory) {
    const Eigen::Vector2d& t = p.T_world_sensor.translation();
    out.push_back({p.stamp, Rigid3d::from_translation_rpy({t.x(), t.y(), 0.0}, 0.0, 0.0, p.T_world_sensor.angle_rad())});
  }
  return out;
}

Trajectory2d to_trajectory_2d(const Trajectory3d& trajectory) {
  Trajectory2d out;
  out.reserve(trajectory.size());
  for (const StampedPose3d& p : trajectory) {
    const Eigen::Vector3d& t = p.T_world_sensor.translation();
    out.push_back({p.stamp, Rigid2d({t.x(), t.y()}, yaw_of(p.T_world_sensor.rotation()))});
  }
  return out;
}

}  // namespace cairn::mapping
