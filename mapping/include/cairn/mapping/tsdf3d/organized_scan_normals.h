#pragma once
// Scan normals from the structured neighbourhood of a lidar scan (for the approximate Euclidean TSDF
// update, thesis 5.5.2). The scan is organized as a rows x columns image, row-major: for a Velodyne
// row = laser ring and column = firing sequence; for an Ouster row = beam and column = measurement
// id. Missing returns are NaN. A point's normal is the cross product of its horizontal and vertical
// neighbour differences (central where both neighbours exist, one-sided otherwise); neighbours further
// away than max_neighbor_distance_m (a depth discontinuity) are not used. The normal's sign is
// arbitrary (the inserter turns it towards the sensor); NaN where it cannot be estimated.
// Works in any frame: a rigid transform of all points rotates the normals alike.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cairn::mapping {

struct OrganizedNormalOptions {
  double max_neighbor_distance_m = 0.5;   // larger gaps are depth discontinuities
  double min_sine = 0.05;                 // |a x b| / (|a||b|) below this: degenerate (collinear) → NaN
};

// `normals` must have the size of `points` (rows * columns); throws std::invalid_argument otherwise.
void estimate_organized_normals(std::span<const Eigen::Vector3d> points, int rows, int columns,
                                const OrganizedNormalOptions& options, std::span<Eigen::Vector3d> normals);

// The same for a scan kept as a list, not an image (a sweep with its missing returns dropped): each
// point's ring (row, in elevation order, as `ring` is in Velodyne and Ouster clouds) and time place it.
// Horizontal neighbours are the previous and next point in time on its ring, vertical ones the points
// nearest in time on the rings just below and above. Holds its scratch, so that estimating the normals
// of one sweep after another does not allocate once the largest sweep has been seen.
class RingScanNormalEstimator {
 public:
  explicit RingScanNormalEstimator(const OrganizedNormalOptions& options = {}) : options_(options) {}
  // One normal per point (NaN where none); throws std::invalid_argument unless the three spans have the
  // same size.
  void estimate(std::span<const Eigen::Vector3f> points, std::span<const std::uint16_t> rings,
                std::span<const std::int64_t> times_ns, std::vector<Eigen::Vector3d>& normals);

 private:
  OrganizedNormalOptions options_;
  std::vector<std::vector<std::uint32_t>> by_ring_;  // point indices per ring, in time order
};

}  // namespace cairn::mapping
