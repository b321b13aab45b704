#include "cairn/mapping/voxel_point_cloud_accumulator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace cairn::mapping {
namespace {

constexpr double kInt32Min = static_cast<double>(std::numeric_limits<std::int32_t>::min());
constexpr double kInt32Max = static_cast<double>(std::numeric_limits<std::int32_t>::max());

// Holds if all three floored voxel coordinates fit in int32 (NaN fails every comparison).
bool floor_fits_int32(const Eigen::Vector3d& floored) {
  return floored.x() >= kInt32Min && floored.x() <= kInt32Max && floored.y() >= kInt32Min &&
         floored.y() <= kInt32Max && floored.z() >= kInt32Min && floored.z() <= kInt32Max;
}

VoxelKey key_from_floored(const Eigen::Vector3d& floored) {
  return VoxelKey{static_cast<std::int32_t>(floored.x()), static_cast<std::int32_t>(floored.y()),
                  static_cast<std::int32_t>(floored.z())};
}

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("VoxelAccumulatorOptions: " + what);
}

}  // namespace

VoxelInsertCounts& VoxelInsertCounts::operator+=(const VoxelInsertCounts& other) {
  inserted += other.inserted;
  rejected_non_finite += other.rejected_non_finite;
  rejected_range += other.rejected_range;
  rejected_outside_grid += other.rejected_outside_grid;
  rejected_capacity += other.rejected_capacity;
  return *this;
}

VoxelPointCloudAccumulator::VoxelPointCloudAccumulator(const VoxelAccumulatorOptions& options)
    : options_(options) {
  require(std::isfinite(options.voxel_size_m) && options.voxel_size_m > 0.0,
          "voxel_size_m must be finite and > 0, got " + std::to_string(options.voxel_size_m));
  require(options.max_points >= 1 && options.max_points < VoxelHashIndex<>::kNotFound,
          "max_points must be in [1, 2^32 - 2], got " + std::to_string(options.max_points));
  require(std::isfinite(options.min_range_m) && options.min_range_m >= 0.0,
          "min_range_m must be finite and >= 0, got " + std::to_string(options.min_range_m));
  require(!std::isnan(options.max_range_m) && options.max_range_m >= options.min_range_m,
          "max_range_m must be >= min_range_m, got " + std::to_string(options.max_range_m));
  inverse_voxel_size_ = 1.0 / options.voxel_size_m;
}

void VoxelPointCloudAccumulator::reserve(std::size_t voxels) {
  const std::size_t n = std::min(voxels, options_.max_points);
  voxels_.reserve(n);
  index_.reserve(n);
}

void VoxelPointCloudAccumulator::clear() {
  voxels_.clear();
  index_.clear();
  counts_ = {};
  last_index_ = VoxelHashIndex<>::kNotFound;
}

VoxelKey VoxelPointCloudAccumulator::voxel_key_of(const Eigen::Vector3d& point_in_map) const {
  return key_from_floored((point_in_map * inverse_voxel_size_).array().floor().matrix());
}

VoxelInsertCounts VoxelPointCloudAccumulator::insert(const PointCloud& cloud_in_sensor,
                                                     const Rigid3d& T_map_sensor) {
  VoxelInsertCounts counts;
  const Eigen::Matrix3d R = T_map_sensor.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_map_sensor.translation();
  const double min_range_sq = options_.min_range_m * options_.min_range_m;
  const double max_range_sq = options_.max_range_m * options_.max_range_m;
  const auto& positions = cloud_in_sensor.positions();
  const auto& intensities = cloud_in_sensor.intensities();

  // Points go through in batches: filter, transform and prefetch every hash slot, then look up (in
  // point order, so results equal a one-by-one loop) and prefetch every voxel record, then update.
  // A map larger than the cache costs two memory misses per point; the batch overlaps them.
  constexpr std::size_t kBatch = 32;
  struct Pending {
    Eigen::Vector3d p_map;
    VoxelKey key;
    float intensity;
    std::uint32_t index;
  };
  std::array<Pending, kBatch> batch;

  for (std::size_t begin = 0; begin < positions.size(); begin += kBatch) {
    const std::size_t end = std::min(positions.size(), begin + kBatch);
    std::size_t n = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p_sensor = positions[i].cast<double>();
      const float intensity = intensities[i];
      if (!std::isfinite(p_sensor.x()) || !std::isfinite(p_sensor.y()) || !std::isfinite(p_sensor.z()) ||
          !std::isfinite(intensity)) {
        ++counts.rejected_non_finite;
        continue;
      }
      const double range_sq = p_sensor.squaredNorm();
      if (range_sq < min_range_sq || range_sq > max_range_sq) {
        ++counts.rejected_range;
        continue;
      }
      const Eigen::Vector3d p_map = R * p_sensor + t;
      const Eigen::Vector3d floored = (p_map * inverse_voxel_size_).array().floor().matrix();
      if (!floor_fits_int32(floored)) {
        ++counts.rejected_outside_grid;
        continue;
      }
      const VoxelKey key = key_from_floored(floored);
      index_.prefetch(key);
      batch[n++] = Pending{p_map, key, intensity, VoxelHashIndex<>::kNotFound};
    }

    for (std::size_t k = 0; k < n; ++k) {
      Pending& pending = batch[k];
      if (last_index_ != VoxelHashIndex<>::kNotFound && pending.key == last_key_) {
        pending.index = last_index_;
        continue;
      }
      if (voxels_.size() < options_.max_points) {
        const auto [found, inserted] =
            index_.find_or_insert(pending.key, static_cast<std::uint32_t>(voxels_.size()));
        if (inserted) voxels_.push_back(VoxelRecord{pending.p_map, pending.intensity, 0});
        pending.index = found;
      } else {
        pending.index = index_.find(pending.key);
        if (pending.index == VoxelHashIndex<>::kNotFound) continue;
      }
      __builtin_prefetch(&voxels_[pending.index]);
      last_key_ = pending.key;
      last_index_ = pending.index;
    }

    for (std::size_t k = 0; k < n; ++k) {
      const Pending& pending = batch[k];
      if (pending.index == VoxelHashIndex<>::kNotFound) {
        ++counts.rejected_capacity;
        continue;
      }
      VoxelRecord& voxel = voxels_[pending.index];
      if (voxel.count < std::numeric_limits<std::uint32_t>::max()) {
        ++voxel.count;
        const double count = static_cast<double>(voxel.count);
        voxel.centroid_in_map += (pending.p_map - voxel.centroid_in_map) / count;
        voxel.intensity = static_cast<float>(voxel.intensity + (static_cast<double>(pending.intensity) - voxel.intensity) / count);
      }
      ++counts.inserted;
    }
  }
  counts_ += counts;
  return counts;
}

std::optional<VoxelPoint> VoxelPointCloudAccumulator::find(const VoxelKey& key) const {
  const std::uint32_t index = index_.find(key);
  if (index == VoxelHashIndex<>::kNotFound) return std::nullopt;
  return point(index);
}

VoxelPoint VoxelPointCloudAccumulator::point(std::size_t i) const {
  const VoxelRecord& voxel = voxels_[i];
  return VoxelPoint{voxel.centroid_in_map.cast<float>(), voxel.intensity, voxel.count};
}

std::vector<VoxelPoint> VoxelPointCloudAccumulator::points() const {
  std::vector<VoxelPoint> out;
  out.reserve(voxels_.size());
  for (std::size_t i = 0; i < voxels_.size(); ++i) out.push_back(point(i));
  return out;
}

VoxelAccumulatorStats VoxelPointCloudAccumulator::stats() const {
  return VoxelAccumulatorStats{counts_, voxels_.size(),
                               voxels_.capacity() * sizeof(VoxelRecord) + index_.memory_bytes()};
}

}  // namespace cairn::mapping
