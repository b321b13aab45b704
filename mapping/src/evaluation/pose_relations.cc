#include "cairn/mapping/evaluation/pose_relations.h"

#include <array>
#include <cmath>
#include <cstdio>

#include "numeric_text_lines.h"

namespace cairn::mapping {

Result<std::vector<PoseRelation2d>> parse_pose_relations(std::string_view text) {
  std::vector<PoseRelation2d> relations;
  Result<void> parsed = detail::for_each_numeric_line(
      text, 8, "t1 t2 x y z roll pitch yaw", [&](std::size_t line_number, std::span<const double> v) -> Result<void> {
        if (std::fabs(v[0]) > 9.0e9 || std::fabs(v[1]) > 9.0e9) {
          return Error{detail::at_line(line_number, "timestamp out of range")};
        }
        PoseRelation2d r;
        r.first_stamp = Time::from_seconds(v[0]);
        r.second_stamp = Time::from_seconds(v[1]);
        r.T_first_second = Rigid2d({v[2], v[3]}, v[7]);
        r.z_m = v[4];
        r.roll_rad = v[5];
        r.pitch_rad = v[6];
        relations.push_back(r);
        return {};
      });
  if (!parsed.ok()) return parsed.error();
  return relations;
}

Result<std::vector<PoseRelation2d>> read_pose_relations_file(const std::string& path) {
  std::string text;
  if (Result<void> r = detail::read_text_file(path, "relations file", text); !r.ok()) return r.error();
  Result<std::vector<PoseRelation2d>> parsed = parse_pose_relations(text);
  if (!parsed) return Error{path + ": " + parsed.error().message};
  return parsed;
}

std::vector<PoseRelation2d> relations_from_trajectory(const Trajectory2d& reference, std::size_t step) {
  std::vector<PoseRelation2d> relations;
  if (step == 0) return relations;
  for (std::size_t i = 0; i + step < reference.size(); ++i) {
    PoseRelation2d r;
    r.first_stamp = reference[i].stamp;
    r.second_stamp = reference[i + step].stamp;
    r.T_first_second = reference[i].T_world_sensor.inverse() * reference[i + step].T_world_sensor;
    relations.push_back(r);
  }
  return relations;
}

std::string format_pose_relations(const std::vector<PoseRelation2d>& relations) {
  std::string out;
  std::array<char, 256> line{};
  for (const PoseRelation2d& r : relations) {
    const int n = std::snprintf(line.data(), line.size(), "%.9f %.9f %.9g %.9g %.9g %.9g %.9g %.9g\n",
                                r.first_stamp.to_seconds(), r.second_stamp.to_seconds(),
                                r.T_first_second.translation().x(), r.T_first_second.translation().y(), r.z_m,
                                r.roll_rad, r.pitch_rad, r.T_first_second.angle_rad());
    if (n > 0) out.append(line.data(), static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace cairn::mapping
