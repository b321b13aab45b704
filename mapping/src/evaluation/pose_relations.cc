#include "cairn/mapping/evaluation/pose_relations.h"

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

}  // namespace

Result<std::vector<PoseRelation2d>> parse_pose_relations(std::string_view text) {
  std::vector<PoseRelation2d> relations;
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
      if (count == v.size()) {
        return Error{"line " + std::to_string(line_number) + ": more than 8 fields; expected t1 t2 x y z roll pitch yaw"};
      }
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v[count]);
      if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v[count])) {
        return Error{"line " + std::to_string(line_number) + ": field " + std::to_string(count + 1) + " '" +
                     std::string(token) + "' is not a finite number; expected t1 t2 x y z roll pitch yaw"};
      }
      ++count;
    }
    if (comment || count == 0) continue;
    if (count != v.size()) {
      return Error{"line " + std::to_string(line_number) + ": " + std::to_string(count) +
                   " fields; expected 8 (t1 t2 x y z roll pitch yaw)"};
    }
    if (std::fabs(v[0]) > 9.0e9 || std::fabs(v[1]) > 9.0e9) {
      return Error{"line " + std::to_string(line_number) + ": timestamp out of range"};
    }
    PoseRelation2d r;
    r.first_stamp = Time::from_seconds(v[0]);
    r.second_stamp = Time::from_seconds(v[1]);
    r.T_first_second = Rigid2d({v[2], v[3]}, v[7]);
    r.z_m = v[4];
    r.roll_rad = v[5];
    r.pitch_rad = v[6];
    relations.push_back(r);
  }
  return relations;
}

Result<std::vector<PoseRelation2d>> read_pose_relations_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open relations file '" + path + "'"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  Result<std::vector<PoseRelation2d>> parsed = parse_pose_relations(buffer.str());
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
