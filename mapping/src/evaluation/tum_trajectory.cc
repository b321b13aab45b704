#include "cairn/mapping/evaluation/tum_trajectory.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

namespace cairn::mapping {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string at_line(std::size_t line_number, const std::string& what) {
  return "line " + std::to_string(line_number) + ": " + what;
}

}  // namespace

Result<Trajectory3d> parse_tum_trajectory(std::string_view text) {
  Trajectory3d out;
  std::size_t line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    std::array<double, 8> v{};
    std::size_t count = 0;
    std::size_t i = 0;
    bool comment = false;
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i])) ++i;
      if (i >= line.size()) break;
      if (count == 0 && line[i] == '#') {
        comment = true;
        break;
      }
      const std::size_t start = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      const std::string_view token = line.substr(start, i - start);
      if (count == v.size()) return Error{at_line(line_number, "more than 8 fields; expected t x y z qx qy qz qw")};
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v[count]);
      if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v[count])) {
        return Error{at_line(line_number, "field " + std::to_string(count + 1) + " '" + std::string(token) +
                                              "' is not a finite number; expected t x y z qx qy qz qw")};
      }
      ++count;
    }
    if (comment || count == 0) continue;
    if (count != v.size()) {
      return Error{at_line(line_number, std::to_string(count) + " fields; expected 8 (t x y z qx qy qz qw)")};
    }
    if (std::fabs(v[0]) > 9.0e9) return Error{at_line(line_number, "timestamp out of range")};
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) return Error{at_line(line_number, "quaternion has zero norm")};
    q.normalize();
    out.push_back({Time::from_seconds(v[0]), Rigid3d({v[1], v[2], v[3]}, q)});
  }
  return out;
}

Result<Trajectory3d> read_tum_trajectory_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open trajectory file '" + path + "'"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  Result<Trajectory3d> parsed = parse_tum_trajectory(buffer.str());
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
