#include "cairn/mapping/evaluation/relative_pose_error.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "cairn/mapping/evaluation/absolute_trajectory_error.h"

namespace cairn::mapping {

Result<RelativePoseError> relative_pose_error(const Trajectory3d& estimate, const Trajectory3d& reference,
                                              const RelativePoseErrorOptions& options) {
  if (options.window_s <= 0.0 && options.delta == 0) return Error{"RPE delta must be at least 1"};
  Result<AssociatedPoses> associated = associate_trajectories(estimate, reference, options.association);
  if (!associated) return associated.error();
  const auto& pairs = associated->pairs;
  std::vector<double> translation;
  std::vector<double> rotation;
  std::vector<std::size_t> starts;
  const Duration window = Duration::seconds(options.window_s);
  std::size_t j = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (options.window_s > 0.0) {
      j = std::max(j, i + 1);
      while (j < pairs.size() && reference[pairs[j].second].stamp - reference[pairs[i].second].stamp < window) ++j;
    } else {
      j = i + options.delta;
    }
    if (j >= pairs.size()) break;
    const Rigid3d est = estimate[pairs[i].first].T_world_sensor.inverse() * estimate[pairs[j].first].T_world_sensor;
    const Rigid3d ref = reference[pairs[i].second].T_world_sensor.inverse() * reference[pairs[j].second].T_world_sensor;
    const Rigid3d e = ref.inverse() * est;
    translation.push_back(e.translation().norm());
    starts.push_back(pairs[i].first);
    rotation.push_back(rotation_angle_deg(e.rotation()));
  }
  if (translation.empty()) return Error{"no pose pair spans the requested delta or window"};
  RelativePoseError out;
  out.pairs = translation.size();
  out.association = associated->used;
  out.translation_m = summarize_errors(translation);
  out.rotation_deg = summarize_errors(rotation);
  out.translation_errors_m = std::move(translation);
  out.pair_start_estimates = std::move(starts);
  return out;
}

}  // namespace cairn::mapping
