#pragma once
// The byte layouts cairnd publishes as sensor_msgs/PointCloud2 (little-endian, is_bigendian = false,
// height 1, dense), and the pure functions that pack cairn's clouds into them.
//
// Sweep (rt/points), point_step 24:  x f32 @0, y f32 @4, z f32 @8, intensity f32 @12, ring u16 @16,
//   (2 bytes padding, zero), time f32 @20 = seconds since header.stamp (the sweep's frame_time),
//   the velodyne_pointcloud convention.
// Map (rt/map/points), point_step 16: x f32 @0, y f32 @4, z f32 @8, intensity f32 @12 (voxel centroids).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "cairn/core/point_cloud.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {

struct PointFieldLayout {
  std::string_view name;
  std::uint32_t offset;
  std::uint8_t datatype;  // sensor_msgs/PointField constants: 2 UINT8, 4 UINT16, 7 FLOAT32, ...
  std::uint32_t count;
};

inline constexpr std::uint8_t kPointFieldUint16 = 4;
inline constexpr std::uint8_t kPointFieldFloat32 = 7;

inline constexpr std::uint32_t kSweepPointStep = 24;
inline constexpr PointFieldLayout kSweepFields[] = {
    {"x", 0, kPointFieldFloat32, 1},         {"y", 4, kPointFieldFloat32, 1},
    {"z", 8, kPointFieldFloat32, 1},         {"intensity", 12, kPointFieldFloat32, 1},
    {"ring", 16, kPointFieldUint16, 1},      {"time", 20, kPointFieldFloat32, 1}};

inline constexpr std::uint32_t kMapPointStep = 16;
inline constexpr PointFieldLayout kMapFields[] = {{"x", 0, kPointFieldFloat32, 1},
                                                  {"y", 4, kPointFieldFloat32, 1},
                                                  {"z", 8, kPointFieldFloat32, 1},
                                                  {"intensity", 12, kPointFieldFloat32, 1}};

// Resizes `out` to cloud.size() * kSweepPointStep and fills it (reuses its capacity).
void pack_sweep(const PointCloud& cloud, std::vector<std::uint8_t>& out);
// Resizes `out` to map.size() * kMapPointStep and fills it in the map's point order.
void pack_map(const mapping::VoxelPointCloudAccumulator& map, std::vector<std::uint8_t>& out);

}  // namespace cairn::daemon
