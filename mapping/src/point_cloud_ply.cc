#include "cairn/mapping/point_cloud_ply.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace cairn::mapping {
namespace {

enum class PlyFormat { kBinaryLittleEndian, kAscii };

constexpr std::size_t kBinaryVertexBytes = 4 * sizeof(float) + sizeof(std::uint32_t);
constexpr std::size_t kVerticesPerChunk = 65536;

// Vertex i of a cloud, for writers that stream from either an accumulator or a span.
using VertexSource = std::function<VoxelPoint(std::size_t)>;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error("PLY '" + path.string() + "': " + what);
}

std::string header(PlyFormat format, std::size_t vertex_count) {
  std::string h = "ply\n";
  h += format == PlyFormat::kAscii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  h += "comment cairn voxel point cloud\n";
  h += "element vertex " + std::to_string(vertex_count) + "\n";
  h += "property float x\nproperty float y\nproperty float z\nproperty float intensity\nproperty uint count\n";
  h += "end_header\n";
  return h;
}

void put_u32_le(char* out, std::uint32_t v) {
  out[0] = static_cast<char>(v & 0xFFU);
  out[1] = static_cast<char>((v >> 8) & 0xFFU);
  out[2] = static_cast<char>((v >> 16) & 0xFFU);
  out[3] = static_cast<char>((v >> 24) & 0xFFU);
}

std::uint32_t get_u32_le(const char* in) {
  const auto b = [in](int i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(in[i])); };
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24);
}

void append_float_text(std::string& out, float value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

void write_ply(const std::filesystem::path& path, PlyFormat format, std::size_t count, const VertexSource& vertex) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) fail(path, "cannot open for writing");
  const std::string h = header(format, count);
  file.write(h.data(), static_cast<std::streamsize>(h.size()));

  std::string chunk;
  for (std::size_t begin = 0; begin < count && file; begin += kVerticesPerChunk) {
    const std::size_t end = std::min(count, begin + kVerticesPerChunk);
    chunk.clear();
    if (format == PlyFormat::kBinaryLittleEndian) {
      chunk.resize((end - begin) * kBinaryVertexBytes);
      char* out = chunk.data();
      for (std::size_t i = begin; i < end; ++i, out += kBinaryVertexBytes) {
        const VoxelPoint p = vertex(i);
        put_u32_le(out + 0, std::bit_cast<std::uint32_t>(p.position_in_map.x()));
        put_u32_le(out + 4, std::bit_cast<std::uint32_t>(p.position_in_map.y()));
        put_u32_le(out + 8, std::bit_cast<std::uint32_t>(p.position_in_map.z()));
        put_u32_le(out + 12, std::bit_cast<std::uint32_t>(p.intensity));
        put_u32_le(out + 16, p.count);
      }
    } else {
      for (std::size_t i = begin; i < end; ++i) {
        const VoxelPoint p = vertex(i);
        append_float_text(chunk, p.position_in_map.x());
        chunk += ' ';
        append_float_text(chunk, p.position_in_map.y());
        chunk += ' ';
        append_float_text(chunk, p.position_in_map.z());
        chunk += ' ';
        append_float_text(chunk, p.intensity);
        chunk += ' ';
        chunk += std::to_string(p.count);
        chunk += '\n';
      }
    }
    file.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
  }
  file.close();
  if (!file) fail(path, "write failed (disk full or I/O error?)");
}

VertexSource from_accumulator(const VoxelPointCloudAccumulator& accumulator) {
  return [&accumulator](std::size_t i) { return accumulator.point(i); };
}

VertexSource from_span(std::span<const VoxelPoint> points) {
  return [points](std::size_t i) { return points[i]; };
}

// Header tokens of one line, split on blanks.
std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

struct ParsedHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::uint64_t vertex_count = 0;
  std::size_t body_offset = 0;  // bytes from the start of the file to the first vertex
};

ParsedHeader parse_header(const std::filesystem::path& path, std::string_view bytes) {
  static constexpr std::array<std::string_view, 5> kNames = {"x", "y", "z", "intensity", "count"};
  ParsedHeader parsed;
  std::size_t position = 0;
  std::size_t line_number = 0;
  bool have_format = false;
  bool have_vertex = false;
  std::size_t properties = 0;
  for (;;) {
    const std::size_t newline = bytes.find('\n', position);
    if (newline == std::string_view::npos) fail(path, "header has no end_header line");
    std::string_view line = bytes.substr(position, newline - position);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    position = newline + 1;
    ++line_number;
    const std::string where = "header line " + std::to_string(line_number) + " '" + std::string(line) + "': ";
    const auto tokens = tokens_of(line);

    if (line_number == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") fail(path, "not a PLY file (first line must be 'ply')");
      continue;
    }
    if (tokens.empty()) continue;
    if (tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    if (tokens[0] == "format") {
      if (have_format || tokens.size() != 3 || tokens[2] != "1.0") fail(path, where + "expected 'format <f> 1.0' once");
      if (tokens[1] == "ascii") {
        parsed.format = PlyFormat::kAscii;
      } else if (tokens[1] == "binary_little_endian") {
        parsed.format = PlyFormat::kBinaryLittleEndian;
      } else {
        fail(path, where + "only ascii and binary_little_endian are supported");
      }
      have_format = true;
    } else if (tokens[0] == "element") {
      if (have_vertex || tokens.size() != 3 || tokens[1] != "vertex") {
        fail(path, where + "expected a single 'element vertex <N>'");
      }
      const auto [end, ec] = std::from_chars(tokens[2].data(), tokens[2].data() + tokens[2].size(), parsed.vertex_count);
      if (ec != std::errc{} || end != tokens[2].data() + tokens[2].size()) fail(path, where + "bad vertex count");
      have_vertex = true;
    } else if (tokens[0] == "property") {
      if (!have_vertex || properties >= kNames.size() || tokens.size() != 3 || tokens[2] != kNames[properties]) {
        fail(path, where + "expected properties float x, y, z, intensity and uint count, in that order");
      }
      const bool is_count = properties == 4;
      const bool type_ok = is_count ? (tokens[1] == "uint" || tokens[1] == "uint32")
                                    : (tokens[1] == "float" || tokens[1] == "float32");
      if (!type_ok) fail(path, where + (is_count ? "count must be uint" : "coordinates and intensity must be float"));
      ++properties;
    } else if (tokens[0] == "end_header") {
      if (!have_format || !have_vertex || properties != kNames.size()) {
        fail(path, "header lacks format, element vertex or one of the five properties");
      }
      parsed.body_offset = position;
      return parsed;
    } else {
      fail(path, where + "unexpected header keyword");
    }
  }
}

std::vector<VoxelPoint> read_binary_body(const std::filesystem::path& path, std::string_view body, std::uint64_t count) {
  if (body.size() / kBinaryVertexBytes < count) {
    fail(path, "body has " + std::to_string(body.size()) + " bytes, too few for " + std::to_string(count) +
                   " vertices of 20 bytes");
  }
  if (body.size() != count * kBinaryVertexBytes) fail(path, "trailing bytes after the last vertex");
  std::vector<VoxelPoint> points(static_cast<std::size_t>(count));
  const char* in = body.data();
  for (VoxelPoint& p : points) {
    p.position_in_map = {std::bit_cast<float>(get_u32_le(in)), std::bit_cast<float>(get_u32_le(in + 4)),
                         std::bit_cast<float>(get_u32_le(in + 8))};
    p.intensity = std::bit_cast<float>(get_u32_le(in + 12));
    p.count = get_u32_le(in + 16);
    in += kBinaryVertexBytes;
  }
  return points;
}

std::vector<VoxelPoint> read_ascii_body(const std::filesystem::path& path, std::string_view body, std::uint64_t count) {
  std::vector<VoxelPoint> points;
  // A vertex line is at least 10 bytes ("0 0 0 0 0\n"), which bounds what an honest file can ask for.
  if (count > body.size() / 10 + 1) fail(path, "element vertex count larger than the body can hold");
  points.reserve(static_cast<std::size_t>(count));
  const char* cursor = body.data();
  const char* const end = body.data() + body.size();
  const auto skip_blanks = [&] {
    while (cursor < end && (*cursor == ' ' || *cursor == '\t' || *cursor == '\r' || *cursor == '\n')) ++cursor;
  };
  for (std::uint64_t v = 0; v < count; ++v) {
    VoxelPoint p;
    std::array<float*, 4> floats = {&p.position_in_map.x(), &p.position_in_map.y(), &p.position_in_map.z(),
                                    &p.intensity};
    for (float* f : floats) {
      skip_blanks();
      const auto result = std::from_chars(cursor, end, *f);
      if (result.ec != std::errc{}) fail(path, "vertex " + std::to_string(v) + ": bad float");
      cursor = result.ptr;
    }
    skip_blanks();
    const auto result = std::from_chars(cursor, end, p.count);
    if (result.ec != std::errc{}) fail(path, "vertex " + std::to_string(v) + ": bad count");
    cursor = result.ptr;
    points.push_back(p);
  }
  skip_blanks();
  if (cursor != end) fail(path, "trailing data after the last vertex");
  return points;
}

}  // namespace

void write_ply_binary(const std::filesystem::path& path, const VoxelPointCloudAccumulator& accumulator) {
  write_ply(path, PlyFormat::kBinaryLittleEndian, accumulator.size(), from_accumulator(accumulator));
}

void write_ply_binary(const std::filesystem::path& path, std::span<const VoxelPoint> points) {
  write_ply(path, PlyFormat::kBinaryLittleEndian, points.size(), from_span(points));
}

void write_ply_ascii(const std::filesystem::path& path, const VoxelPointCloudAccumulator& accumulator) {
  write_ply(path, PlyFormat::kAscii, accumulator.size(), from_accumulator(accumulator));
}

void write_ply_ascii(const std::filesystem::path& path, std::span<const VoxelPoint> points) {
  write_ply(path, PlyFormat::kAscii, points.size(), from_span(points));
}

std::vector<VoxelPoint> read_ply(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) fail(path, "cannot open for reading");
  const std::streamoff size = file.tellg();
  if (size < 0) fail(path, "cannot determine the file size");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  file.seekg(0);
  if (!file.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) fail(path, "read failed");
  const ParsedHeader header = parse_header(path, bytes);
  const std::string_view body = std::string_view(bytes).substr(header.body_offset);
  return header.format == PlyFormat::kBinaryLittleEndian ? read_binary_body(path, body, header.vertex_count)
                                                         : read_ascii_body(path, body, header.vertex_count);
}

}  // namespace cairn::mapping
