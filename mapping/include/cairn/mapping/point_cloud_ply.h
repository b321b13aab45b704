#pragma once
// PLY files of voxel-filtered point clouds (the map export of VoxelPointCloudAccumulator).
//
// One layout, in binary little-endian or ASCII:
//   ply
//   format binary_little_endian 1.0        (or: format ascii 1.0)
//   comment cairn voxel point cloud
//   element vertex <N>
//   property float x                       map frame, metres
//   property float y
//   property float z
//   property float intensity               mean intensity of the voxel's points
//   property uint count                    points averaged into the vertex
//   end_header
// followed by N vertices (20 bytes each in binary; one line of 5 values each in ASCII). Type names are
// those of the original PLY specification, which every reader knows. ASCII floats are written in the
// shortest form that reads back to the same float, so both variants round-trip bit for bit. The header
// holds no time or host name: the same points always give the same bytes.
//
// These are export/tool functions, not hot-path code: they throw std::runtime_error whose message names
// the file on any I/O or format failure. A file that fails half-way may be left truncated.

#include <filesystem>
#include <span>
#include <vector>

#include "cairn/mapping/voxel_point.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::mapping {

// Writes the accumulator's points in first-hit order, streaming (no full copy of the cloud).
void write_ply_binary(const std::filesystem::path& path, const VoxelPointCloudAccumulator& accumulator);
void write_ply_binary(const std::filesystem::path& path, std::span<const VoxelPoint> points);

// Same layout as text; for tests, debugging and small clouds.
void write_ply_ascii(const std::filesystem::path& path, const VoxelPointCloudAccumulator& accumulator);
void write_ply_ascii(const std::filesystem::path& path, std::span<const VoxelPoint> points);

// Reads a file of exactly the layout above (binary_little_endian or ascii; "uint32"/"float32" are
// accepted as type names too; comment and obj_info lines are skipped). Any other element, property,
// format, a short body or trailing data is an error.
std::vector<VoxelPoint> read_ply(const std::filesystem::path& path);

}  // namespace cairn::mapping
