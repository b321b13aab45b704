#include "cairn/core/point_cloud.h"

namespace cairn {

void PointCloud::reserve(std::size_t n) {
  positions_.reserve(n);
  time_offsets_ns_.reserve(n);
  intensities_.reserve(n);
  rings_.reserve(n);
}

void PointCloud::clear() {
  positions_.clear();
  time_offsets_ns_.clear();
  intensities_.clear();
  rings_.clear();
}

void PointCloud::push_back(const Eigen::Vector3f& position, std::int64_t time_offset_ns, float intensity,
                           std::uint16_t ring) {
  positions_.push_back(position);
  time_offsets_ns_.push_back(time_offset_ns);
  intensities_.push_back(intensity);
  rings_.push_back(ring);
}

}  // namespace cairn
