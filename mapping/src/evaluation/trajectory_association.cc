#include "cairn/mapping/evaluation/trajectory_association.h"

#include <algorithm>
#include <numeric>
#include <string>

namespace cairn::mapping {

Result<AssociatedPoses> associate_trajectories(const Trajectory3d& estimate, const Trajectory3d& reference,
                                               const AssociationOptions& options) {
  if (estimate.empty()) return Error{"the estimated trajectory is empty"};
  if (reference.empty()) return Error{"the reference trajectory is empty"};
  AssociatedPoses out;
  TrajectoryAssociation mode = options.mode;
  if (mode == TrajectoryAssociation::kAutomatic) {
    mode = estimate.size() == reference.size() ? TrajectoryAssociation::kByIndex : TrajectoryAssociation::kByStamp;
  }
  out.used = mode;
  if (mode == TrajectoryAssociation::kByIndex) {
    if (estimate.size() != reference.size()) {
      return Error{"association by index needs equal sizes: estimate has " + std::to_string(estimate.size()) +
                   " poses, reference " + std::to_string(reference.size())};
    }
    for (std::size_t i = 0; i < estimate.size(); ++i) out.pairs.emplace_back(i, i);
    return out;
  }
  std::vector<std::size_t> order(reference.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return reference[a].stamp < reference[b].stamp; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (reference[order[i]].stamp == reference[order[i - 1]].stamp) {
      return Error{"the reference has two poses at " + std::to_string(reference[order[i]].stamp.to_seconds()) +
                   " s; associate by index instead"};
    }
  }
  for (std::size_t e = 0; e < estimate.size(); ++e) {
    const Time t = estimate[e].stamp;
    const auto it = std::lower_bound(order.begin(), order.end(), t,
                                     [&](std::size_t a, Time value) { return reference[a].stamp < value; });
    std::size_t best = reference.size();
    Duration best_gap = options.stamp_tolerance;
    if (it != order.end() && reference[*it].stamp - t <= best_gap) {
      best = *it;
      best_gap = reference[*it].stamp - t;
    }
    if (it != order.begin() && t - reference[*(it - 1)].stamp <= best_gap) best = *(it - 1);
    if (best == reference.size()) {
      ++out.unmatched;
    } else {
      out.pairs.emplace_back(e, best);
    }
  }
  if (out.pairs.empty()) return Error{"no estimated pose has a reference pose within the stamp tolerance"};
  return out;
}

}  // namespace cairn::mapping
