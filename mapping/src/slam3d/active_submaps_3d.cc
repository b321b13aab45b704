#include "cairn/mapping/slam3d/active_submaps_3d.h"

namespace cairn::mapping {

ActiveSubmaps3d::ActiveSubmaps3d(const Submap3dOptions& options) : options_(options) {
  // Validate once up front (throws on bad options) rather than at the first sweep.
  Submap3d probe(Rigid3d::identity(), options_);
}

std::shared_ptr<const Submap3d> ActiveSubmaps3d::matching_submap() const {
  return active_.empty() ? nullptr : active_.front();
}

InsertionResult3d ActiveSubmaps3d::insert(std::span<const Eigen::Vector3d> ends, std::span<const Eigen::Vector3d> origins,
                                          std::span<const Eigen::Vector3d> normals, const Rigid3d& T_local_sensor) {
  InsertionResult3d result;
  const std::size_t half = (options_.insertions_per_submap + 1) / 2;
  if (active_.empty() || (active_.size() == 1 && active_.back()->insertion_count() >= half)) {
    active_.push_back(std::make_shared<Submap3d>(T_local_sensor, options_));
    ++started_;
  }
  for (const std::shared_ptr<Submap3d>& submap : active_) {
    submap->insert(ends, origins, normals);
    result.inserted_into.push_back(submap);
  }
  while (!active_.empty() && active_.front()->finished()) {
    result.finished.push_back(active_.front());
    active_.pop_front();
  }
  if (active_.empty()) {
    active_.push_back(std::make_shared<Submap3d>(T_local_sensor, options_));
    ++started_;
  }
  return result;
}

}  // namespace cairn::mapping
