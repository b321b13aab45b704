#pragma once
// A 3D occupancy probability grid, the map Cartographer's 3D scan matcher registers against; cairn
// keeps it only as the ablation of the TSDF (issue 6 item 5: "TSDF vs a probability grid matched the
// Cartographer way"). Each voxel holds the probability that it is occupied, clamped to
// [kMinProbability, kMaxProbability], or 0 for never observed; sparse 8 x 8 x 8-voxel blocks with
// TsdfGrid3d's layout (voxel (i, j, k) covers [i r, (i+1) r) ..., its value at its centre).
//
// Updates are Bayesian in odds: odds' = odds x odds(observation); an unknown voxel takes the
// observation's probability. A voxel is updated at most once per insertion (the id passed in), so a
// voxel both hit and passed through by one sweep counts as hit (hits are applied first).
// Not thread-safe: one writer, or any number of readers while nobody writes.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>

#include <Eigen/Core>

namespace cairn::mapping {

// Trilinear interpolation result: probability and its gradient in the map frame (1/m).
struct ProbabilitySample3d {
  double probability = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

class ProbabilityGrid3d {
 public:
  static constexpr float kMinProbability = 0.1F;
  static constexpr float kMaxProbability = 0.9F;

  // Throws std::invalid_argument unless resolution_m > 0.
  explicit ProbabilityGrid3d(double resolution_m);

  double resolution_m() const { return resolution_m_; }
  Eigen::Vector3i voxel_index(const Eigen::Vector3d& point_in_map) const;

  // 0 for a voxel never observed.
  float probability(const Eigen::Vector3i& index) const;
  // Applies one observation (probability in (0, 1)) unless this insertion already updated the voxel.
  void update(const Eigen::Vector3i& index, float observation_probability, std::uint32_t insertion);

  // Trilinear interpolation between the eight voxel centres around the point; unknown voxels count as
  // kMinProbability (free), as in Cartographer, so an unobserved region gives no pull.
  ProbabilitySample3d interpolate(const Eigen::Vector3d& point_in_map) const;

  std::size_t block_count() const { return blocks_.size(); }
  std::size_t known_voxel_count() const;

 private:
  static constexpr int kBlockEdgeVoxels = 8;
  struct Voxel {
    float probability = 0.0F;       // 0 = unknown
    std::uint32_t insertion = 0;    // id + 1 of the last insertion that updated it; 0 = none
  };
  struct Block {
    Voxel voxels[kBlockEdgeVoxels * kBlockEdgeVoxels * kBlockEdgeVoxels];
  };
  const Voxel* find(const Eigen::Vector3i& index) const;

  double resolution_m_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Block>> blocks_;
};

}  // namespace cairn::mapping
