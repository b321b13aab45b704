#pragma once
// Voxel-filtered point cloud accumulator (thesis ch. 6.7): builds one map-frame point cloud from many
// sensor clouds, keeping a single point per cubic voxel so the map stays bounded however long the robot
// looks at the same wall.
//
// Per voxel it keeps the running centroid of every point that fell into it, the running mean of their
// intensities and their count (a centroid lies on the surface better than "first point wins" and does
// not depend on which sweep saw the voxel first). Update: n += 1; c += (p - c) / n. The centroid is held
// in double: a float centroid 100 m from the origin has a 7.6e-6 m ulp and would stop moving after a few
// thousand points. Memory is 32 B per voxel record plus 23-46 B of hash table, and up to twice the
// records while the array grows unless reserve() was called (stats().memory_bytes says what is held).
// Once a voxel's count reaches 2^32 - 1 it stops changing (further points are still counted inserted).
//
// Per point, in this order:
//   1. rejected as non-finite if x, y, z or intensity is NaN or infinite;
//   2. rejected by range unless min_range_m <= |point_in_sensor| <= max_range_m (sensor-frame distance
//      from the sensor origin, so the filter does not depend on where the robot is);
//   3. transformed: point_in_map = T_map_sensor * point_in_sensor (double precision);
//   4. rejected as outside the grid if a voxel coordinate does not fit in int32;
//   5. added to its voxel; a point for a new voxel is rejected for capacity once `max_points` voxels
//      exist (existing voxels keep being refined).
// Every point is counted exactly once, by outcome.
//
// Output order is the order in which voxels were first hit, so the same inserts always produce the same
// sequence of points (and byte-identical files), whatever the hash table's capacity.
//
// Not thread-safe: one writer; concurrent const access only while nobody inserts. insert() throws only
// std::bad_alloc, and allocates only when the voxel array or the hash table grows; reserve() avoids that.
// (It handles points in small batches with prefetching to hide cache misses in a large map; the result
// is the same as inserting the points one by one.)

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/point_cloud.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/voxel_hash_index.h"
#include "cairn/mapping/voxel_key.h"
#include "cairn/mapping/voxel_point.h"

namespace cairn::mapping {

struct VoxelAccumulatorOptions {
  double voxel_size_m = 0.05;           // edge of a cubic voxel; > 0
  std::size_t max_points = 20'000'000;  // voxels kept at most (each becomes one output point); >= 1
  double min_range_m = 0.3;             // closer points are rejected (returns from the robot itself); >= 0
  double max_range_m = 120.0;           // farther points are rejected; >= min_range_m (may be +inf)
};

// Outcome counts of the points handed to insert(); their sum is the number of points handed in.
struct VoxelInsertCounts {
  std::uint64_t inserted = 0;               // added to a new or existing voxel
  std::uint64_t rejected_non_finite = 0;    // NaN / inf in position or intensity
  std::uint64_t rejected_range = 0;         // outside [min_range_m, max_range_m] from the sensor
  std::uint64_t rejected_outside_grid = 0;  // voxel coordinate beyond int32 (|p| > ~1e8 m at 5 cm)
  std::uint64_t rejected_capacity = 0;      // would have created voxel number max_points + 1

  std::uint64_t total() const {
    return inserted + rejected_non_finite + rejected_range + rejected_outside_grid + rejected_capacity;
  }
  VoxelInsertCounts& operator+=(const VoxelInsertCounts& other);
};

struct VoxelAccumulatorStats {
  VoxelInsertCounts points;      // cumulative since construction or clear()
  std::size_t voxels = 0;        // == size()
  std::size_t memory_bytes = 0;  // heap held by the voxel array and hash table (capacity, not size)
};

class VoxelPointCloudAccumulator {
 public:
  // Throws std::invalid_argument naming the field if an option is out of range.
  explicit VoxelPointCloudAccumulator(const VoxelAccumulatorOptions& options);

  // Adds every point of `cloud_in_sensor`, placed in the map by `T_map_sensor` (per-point time offsets
  // are ignored: motion-compensate before calling). Returns this call's outcome counts.
  VoxelInsertCounts insert(const PointCloud& cloud_in_sensor, const Rigid3d& T_map_sensor);

  // Preallocates room for `voxels` voxels (clamped to max_points). Throws std::length_error if the
  // allocation is impossible; call at start-up.
  void reserve(std::size_t voxels);

  // Forgets all voxels and counts; keeps allocated memory.
  void clear();

  // Voxel of a map-frame point, with the same rounding insert() uses. Meaningful only for finite points
  // inside the int32 grid.
  VoxelKey voxel_key_of(const Eigen::Vector3d& point_in_map) const;

  // The voxel's point, or std::nullopt if no point fell into `key`.
  std::optional<VoxelPoint> find(const VoxelKey& key) const;

  // Number of voxels, and voxel i's point (i < size()) in first-hit order; the centroid is rounded to
  // float here.
  std::size_t size() const { return voxels_.size(); }
  VoxelPoint point(std::size_t i) const;
  // All points in first-hit order (a copy: 20 B per voxel).
  std::vector<VoxelPoint> points() const;

  VoxelAccumulatorStats stats() const;
  const VoxelAccumulatorOptions& options() const { return options_; }
  // Slots of the hash table; with voxel_key_hash() this gives the bucket of a key (bucket_count is a
  // power of two: bucket = hash & (bucket_count - 1)).
  std::size_t hash_bucket_count() const { return index_.bucket_count(); }

 private:
  struct VoxelRecord {
    Eigen::Vector3d centroid_in_map;
    float intensity;
    std::uint32_t count;
  };

  VoxelAccumulatorOptions options_;
  double inverse_voxel_size_ = 0.0;
  std::vector<VoxelRecord> voxels_;
  VoxelHashIndex<> index_;
  VoxelInsertCounts counts_;
  // Consecutive lidar returns mostly share a voxel; remembering the last one skips most hash probes.
  VoxelKey last_key_;
  std::uint32_t last_index_ = VoxelHashIndex<>::kNotFound;
};

}  // namespace cairn::mapping
