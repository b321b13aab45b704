#include "cairn/daemon/point_cloud2_layout.h"

#include <cstring>

#include <gtest/gtest.h>

namespace cairn::daemon {
namespace {

float f32_at(const std::vector<std::uint8_t>& b, std::size_t off) {
  float v = 0;
  std::memcpy(&v, b.data() + off, 4);
  return v;
}

TEST(PointCloud2Layout, SweepPacksEveryFieldAtItsDeclaredOffset) {
  PointCloud cloud;
  cloud.push_back({1.5F, -2.0F, 3.25F}, 0, 7.0F, 3);
  cloud.push_back({-0.5F, 0.0F, 9.0F}, 50'000'000, 100.0F, 15);  // 50 ms after frame_time
  std::vector<std::uint8_t> bytes;
  pack_sweep(cloud, bytes);
  ASSERT_EQ(bytes.size(), 2 * kSweepPointStep);
  const std::size_t p = kSweepPointStep;  // second point
  EXPECT_EQ(f32_at(bytes, p + kSweepFields[0].offset), -0.5F);
  EXPECT_EQ(f32_at(bytes, p + kSweepFields[2].offset), 9.0F);
  EXPECT_EQ(f32_at(bytes, p + kSweepFields[3].offset), 100.0F);
  std::uint16_t ring = 0;
  std::memcpy(&ring, bytes.data() + p + kSweepFields[4].offset, 2);
  EXPECT_EQ(ring, 15);
  EXPECT_FLOAT_EQ(f32_at(bytes, p + kSweepFields[5].offset), 0.05F);
  EXPECT_EQ(f32_at(bytes, kSweepFields[1].offset), -2.0F);
  EXPECT_EQ(bytes[18], 0);  // padding is zeroed (deterministic bytes, CRC comparable)
  EXPECT_EQ(bytes[19], 0);
}

TEST(PointCloud2Layout, FieldsFitInsideThePointStep) {
  for (const auto& f : kSweepFields) EXPECT_LE(f.offset + (f.datatype == kPointFieldUint16 ? 2U : 4U), kSweepPointStep);
  for (const auto& f : kMapFields) EXPECT_LE(f.offset + 4U, kMapPointStep);
}

TEST(PointCloud2Layout, MapPacksVoxelCentroidsInMapOrder) {
  mapping::VoxelAccumulatorOptions o;
  o.voxel_size_m = 1.0;
  o.min_range_m = 0.0;
  mapping::VoxelPointCloudAccumulator map(o);
  PointCloud cloud;
  cloud.push_back({0.2F, 0.2F, 0.2F}, 0, 10.0F, 0);
  cloud.push_back({5.5F, 0.5F, 0.5F}, 0, 20.0F, 0);
  (void)map.insert(cloud, Rigid3d::identity());
  std::vector<std::uint8_t> bytes;
  pack_map(map, bytes);
  ASSERT_EQ(bytes.size(), 2 * kMapPointStep);
  EXPECT_FLOAT_EQ(f32_at(bytes, 0), map.point(0).position_in_map.x());
  EXPECT_FLOAT_EQ(f32_at(bytes, kMapPointStep + 0), map.point(1).position_in_map.x());
  EXPECT_FLOAT_EQ(f32_at(bytes, kMapPointStep + 12), map.point(1).intensity);
}

}  // namespace
}  // namespace cairn::daemon
