#pragma once
// A triangle mesh of the world (ground truth for map accuracy) and a strict reader of the Wavefront OBJ
// subset that describes one: `cairn-sim --world-mesh` writes exactly this subset.
//
//   v X Y Z                     vertex, metres (exactly three numbers)
//   f I J K ...                 face of 3 or more vertices; an index is "i", "i/t", "i//n" or "i/t/n",
//                               1-based, or negative (relative to the vertices read so far). Polygons
//                               are split into a fan (0, k, k + 1): correct for convex faces only.
//   # ...                       comment; blank lines are ignored
//   vt vn vp o g s usemtl mtllib   accepted and ignored (they carry no geometry)
//
// Anything else (points, lines, curves, a bad number, an index out of range) is an error. Tool code, not
// hot path: errors throw std::runtime_error "FILE:LINE: what".

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace cairn::mapping {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;           // metres, in the mesh's (world) frame
  std::vector<std::array<std::uint32_t, 3>> triangles;  // 0-based indices into vertices
};

// `source_name` is the FILE part of error messages.
TriangleMesh parse_obj(std::string_view text, std::string_view source_name);
TriangleMesh read_obj(const std::filesystem::path& path);

// Surface area of triangle `index` (m^2); 0 for a degenerate one.
double triangle_area(const TriangleMesh& mesh, std::size_t index);

}  // namespace cairn::mapping
