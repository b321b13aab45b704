#pragma once
// A point cloud in structure-of-arrays form with a time per point, as lidar-inertial odometry needs to
// place every point at its own time. `frame_time` is the reference time; per-point times are offsets
// from it in nanoseconds (a sweep lasts < 2 s, so int32 ns would overflow: int64 is used).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/time.h"

namespace cairn {

class PointCloud {
 public:
  PointCloud() = default;

  // Reserve capacity once so the hot path never reallocates.
  void reserve(std::size_t n);
  void clear();
  void push_back(const Eigen::Vector3f& position, std::int64_t time_offset_ns, float intensity, std::uint16_t ring);

  std::size_t size() const { return positions_.size(); }
  bool empty() const { return positions_.empty(); }
  std::size_t capacity() const { return positions_.capacity(); }

  const std::vector<Eigen::Vector3f>& positions() const { return positions_; }
  std::vector<Eigen::Vector3f>& mutable_positions() { return positions_; }
  const std::vector<std::int64_t>& time_offsets_ns() const { return time_offsets_ns_; }
  const std::vector<float>& intensities() const { return intensities_; }
  const std::vector<std::uint16_t>& rings() const { return rings_; }

  Time point_time(std::size_t i) const { return frame_time + Duration::nanoseconds(time_offsets_ns_[i]); }

  Time frame_time;
  std::string frame_id;

 private:
  std::vector<Eigen::Vector3f> positions_;
  std::vector<std::int64_t> time_offsets_ns_;
  std::vector<float> intensities_;
  std::vector<std::uint16_t> rings_;
};

}  // namespace cairn
