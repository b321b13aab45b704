#include "cairn/mapping/evaluation/triangle_mesh.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace cairn::mapping {
namespace {

[[noreturn]] void fail(std::string_view source, std::size_t line, const std::string& what) {
  throw std::runtime_error(std::string(source) + ":" + std::to_string(line) + ": " + what);
}

// Splits on spaces and tabs; a trailing '\r' (CRLF files) is whitespace too.
std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool parse_double(std::string_view word, double& value) {
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  return ec == std::errc() && end == word.data() + word.size() && std::isfinite(value);
}

// The vertex part of "i", "i/t", "i//n" or "i/t/n" as a 0-based index, or fails.
std::uint32_t parse_vertex_reference(std::string_view word, std::size_t vertices_so_far, std::string_view source,
                                     std::size_t line) {
  const std::string_view index_text = word.substr(0, word.find('/'));
  long long index = 0;
  const auto [end, ec] = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
  if (ec != std::errc() || end != index_text.data() + index_text.size() || index == 0) {
    fail(source, line, "bad face vertex '" + std::string(word) + "' (expected a non-zero integer index)");
  }
  const long long resolved = index > 0 ? index - 1 : static_cast<long long>(vertices_so_far) + index;
  if (resolved < 0 || resolved >= static_cast<long long>(vertices_so_far)) {
    fail(source, line, "face vertex " + std::to_string(index) + " out of range (" + std::to_string(vertices_so_far) +
                           " vertices so far)");
  }
  return static_cast<std::uint32_t>(resolved);
}

bool is_ignored_keyword(std::string_view keyword) {
  return keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "o" || keyword == "g" || keyword == "s" ||
         keyword == "usemtl" || keyword == "mtllib";
}

}  // namespace

TriangleMesh parse_obj(std::string_view text, std::string_view source_name) {
  TriangleMesh mesh;
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    const std::vector<std::string_view> words = split_words(line);
    if (words.empty() || words[0].front() == '#') continue;
    const std::string_view keyword = words[0];
    if (keyword == "v") {
      if (words.size() != 4) fail(source_name, line_number, "vertex needs exactly 3 coordinates: 'v X Y Z'");
      Eigen::Vector3d v;
      for (int axis = 0; axis < 3; ++axis) {
        if (!parse_double(words[axis + 1], v[axis])) {
          fail(source_name, line_number, "bad vertex coordinate '" + std::string(words[axis + 1]) + "'");
        }
      }
      mesh.vertices.push_back(v);
    } else if (keyword == "f") {
      if (words.size() < 4) fail(source_name, line_number, "face needs at least 3 vertices: 'f I J K ...'");
      std::vector<std::uint32_t> polygon;
      for (std::size_t k = 1; k < words.size(); ++k) {
        polygon.push_back(parse_vertex_reference(words[k], mesh.vertices.size(), source_name, line_number));
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    } else if (!is_ignored_keyword(keyword)) {
      fail(source_name, line_number, "unsupported OBJ statement '" + std::string(keyword) + "' (expected v or f)");
    }
  }
  return mesh;
}

TriangleMesh read_obj(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error("read of '" + path.string() + "' failed");
  return parse_obj(text.str(), path.string());
}

double triangle_area(const TriangleMesh& mesh, std::size_t index) {
  const auto& t = mesh.triangles[index];
  const Eigen::Vector3d& a = mesh.vertices[t[0]];
  return 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
}

}  // namespace cairn::mapping
