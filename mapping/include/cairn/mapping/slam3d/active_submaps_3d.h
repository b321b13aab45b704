#pragma once
// The two overlapping active submaps of Cartographer's local SLAM: every sweep goes into both; when
// the older one finishes, it is handed out (for the pose graph and the constraint search) and a new
// one starts at the current pose. Registration matches against the older, fuller submap. The first
// submap is alone until it holds half its insertions, so consecutive submaps overlap by half.

#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "cairn/mapping/slam3d/submap_3d.h"

namespace cairn::mapping {

struct InsertionResult3d {
  std::vector<std::shared_ptr<const Submap3d>> finished;  // submaps finished by this insertion
  std::vector<std::shared_ptr<const Submap3d>> inserted_into;
};

class ActiveSubmaps3d {
 public:
  explicit ActiveSubmaps3d(const Submap3dOptions& options);

  // The submap to register against (the oldest active one); null before the first insertion.
  std::shared_ptr<const Submap3d> matching_submap() const;
  const std::deque<std::shared_ptr<Submap3d>>& active() const { return active_; }

  // Inserts a sweep (local frame, see Submap3d::insert) taken at T_local_sensor; starts new submaps at
  // that pose as needed.
  InsertionResult3d insert(std::span<const Eigen::Vector3d> ends_in_local, std::span<const Eigen::Vector3d> origins_in_local,
                           std::span<const Eigen::Vector3d> normals_in_local, const Rigid3d& T_local_sensor);

  std::size_t submaps_started() const { return started_; }

 private:
  Submap3dOptions options_;
  std::deque<std::shared_ptr<Submap3d>> active_;
  std::size_t started_ = 0;
};

}  // namespace cairn::mapping
