#pragma once
// One point of a voxel-filtered cloud: the centroid of the points that fell into one voxel, their mean
// intensity and how many there were. This is also the vertex layout of cairn's PLY point-cloud files.

#include <cstdint>

#include <Eigen/Core>

namespace cairn::mapping {

struct VoxelPoint {
  Eigen::Vector3f position_in_map = Eigen::Vector3f::Zero();  // metres, centroid of the voxel's points
  float intensity = 0.0F;                                     // mean of the points' intensities
  std::uint32_t count = 0;                                    // points averaged (saturates at 2^32 - 1)

  friend bool operator==(const VoxelPoint&, const VoxelPoint&) = default;
};

}  // namespace cairn::mapping
