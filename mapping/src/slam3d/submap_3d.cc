#include "cairn/mapping/slam3d/submap_3d.h"

#include <stdexcept>

namespace cairn::mapping {

Submap3d::Submap3d(const Rigid3d& T_local_submap, const Submap3dOptions& options)
    : T_local_submap_(T_local_submap),
      T_submap_local_(T_local_submap.inverse()),
      insertions_per_submap_(options.insertions_per_submap),
      inserter_(options.inserter),
      map_(options.map),
      probability_inserter_(options.probability_inserter) {
  if (options.insertions_per_submap == 0) throw std::invalid_argument("Submap3d: insertions_per_submap must be >= 1");
  if (options.probability_grids) {
    for (int level = 0; level < map_.level_count(); ++level) probability_.emplace_back(map_.level(level).resolution_m());
  }
}

bool Submap3d::insert(std::span<const Eigen::Vector3d> ends_in_local, std::span<const Eigen::Vector3d> origins_in_local,
                      std::span<const Eigen::Vector3d> normals_in_local) {
  if (finished()) return false;
  ends_.resize(ends_in_local.size());
  for (std::size_t i = 0; i < ends_in_local.size(); ++i) ends_[i] = T_submap_local_ * ends_in_local[i];
  origins_.resize(origins_in_local.size());
  for (std::size_t i = 0; i < origins_in_local.size(); ++i) origins_[i] = T_submap_local_ * origins_in_local[i];
  normals_.resize(normals_in_local.size());
  for (std::size_t i = 0; i < normals_in_local.size(); ++i) normals_[i] = T_submap_local_.rotation() * normals_in_local[i];
  map_.insert(inserter_, ends_, origins_, normals_);
  for (ProbabilityGrid3d& grid : probability_) {
    probability_inserter_.insert(ends_, origins_, static_cast<std::uint32_t>(insertions_), grid);
  }
  ++insertions_;
  return true;
}

}  // namespace cairn::mapping
