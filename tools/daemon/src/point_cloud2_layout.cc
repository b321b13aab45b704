#include "cairn/daemon/point_cloud2_layout.h"

#include <bit>
#include <cstring>

namespace cairn::daemon {
namespace {

static_assert(std::endian::native == std::endian::little, "PointCloud2 layouts are packed little-endian");

inline void put_f32(std::uint8_t* p, float v) { std::memcpy(p, &v, 4); }
inline void put_u16(std::uint8_t* p, std::uint16_t v) { std::memcpy(p, &v, 2); }

}  // namespace

void pack_sweep(const PointCloud& cloud, std::vector<std::uint8_t>& out) {
  const std::size_t n = cloud.size();
  out.resize(n * kSweepPointStep);
  const auto& positions = cloud.positions();
  const auto& times = cloud.time_offsets_ns();
  const auto& intensities = cloud.intensities();
  const auto& rings = cloud.rings();
  std::uint8_t* p = out.data();
  for (std::size_t i = 0; i < n; ++i, p += kSweepPointStep) {
    put_f32(p + 0, positions[i].x());
    put_f32(p + 4, positions[i].y());
    put_f32(p + 8, positions[i].z());
    put_f32(p + 12, intensities[i]);
    put_u16(p + 16, rings[i]);
    put_u16(p + 18, 0);
    put_f32(p + 20, static_cast<float>(static_cast<double>(times[i]) * 1e-9));
  }
}

void pack_map(const mapping::VoxelPointCloudAccumulator& map, std::vector<std::uint8_t>& out) {
  const std::size_t n = map.size();
  out.resize(n * kMapPointStep);
  std::uint8_t* p = out.data();
  for (std::size_t i = 0; i < n; ++i, p += kMapPointStep) {
    const mapping::VoxelPoint v = map.point(i);
    put_f32(p + 0, v.position_in_map.x());
    put_f32(p + 4, v.position_in_map.y());
    put_f32(p + 8, v.position_in_map.z());
    put_f32(p + 12, v.intensity);
  }
}

}  // namespace cairn::daemon
