#include "cairn/mapping/evaluation/absolute_trajectory_error.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cairn::mapping {

double rotation_angle_deg(const Eigen::Quaterniond& rotation) {
  const double w = std::min(1.0, std::fabs(rotation.normalized().w()));
  return 2.0 * std::acos(w) * 180.0 / std::numbers::pi;
}

Result<AbsoluteTrajectoryError> absolute_trajectory_error(const Trajectory3d& estimate, const Trajectory3d& reference,
                                                          const AbsoluteTrajectoryErrorOptions& options) {
  Result<AssociatedPoses> associated = associate_trajectories(estimate, reference, options.association);
  if (!associated) return associated.error();
  std::vector<Eigen::Vector3d> est;
  std::vector<Eigen::Vector3d> ref;
  est.reserve(associated->pairs.size());
  ref.reserve(associated->pairs.size());
  for (const auto& [e, r] : associated->pairs) {
    est.push_back(estimate[e].T_world_sensor.translation());
    ref.push_back(reference[r].T_world_sensor.translation());
  }
  Result<Rigid3d> alignment = align_positions(est, ref, options.alignment);
  if (!alignment) return alignment.error();
  AbsoluteTrajectoryError out;
  out.T_reference_estimate = *alignment;
  out.unmatched = associated->unmatched;
  out.association = associated->used;
  out.pairs = associated->pairs;
  std::vector<double> rotation_errors;
  for (const auto& [e, r] : associated->pairs) {
    const Rigid3d aligned = *alignment * estimate[e].T_world_sensor;
    const Rigid3d& truth = reference[r].T_world_sensor;
    out.translation_errors_m.push_back((truth.translation() - aligned.translation()).norm());
    rotation_errors.push_back(rotation_angle_deg(truth.rotation().inverse() * aligned.rotation()));
  }
  out.translation_m = summarize_errors(out.translation_errors_m);
  out.rotation_deg = summarize_errors(rotation_errors);
  return out;
}

}  // namespace cairn::mapping
