#pragma once
// Relative pose error (Sturm et al. 2012): after association, for pose pairs (i, j) of the associated
// sequence the error E = (Ref_i^-1 Ref_j)^-1 (Est_i^-1 Est_j); translational error |t(E)| (metres),
// rotational error angle(E) (degrees). Pairs: j = i + delta (by index), or with a time window j is the
// first associated pose whose reference stamp is at least window_s after pose i's (pairs that would
// run past the end are dropped). No alignment is needed (relative motions are frame-free).

#include <cstddef>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/mapping/evaluation/error_statistics.h"
#include "cairn/mapping/evaluation/trajectory_association.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"

namespace cairn::mapping {

struct RelativePoseErrorOptions {
  AssociationOptions association;
  std::size_t delta = 1;       // pair step in associated poses (used when window_s <= 0)
  double window_s = 0.0;       // > 0: pairs by time window instead of by delta
};

struct RelativePoseError {
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;
  std::size_t pairs = 0;
  TrajectoryAssociation association = TrajectoryAssociation::kByIndex;
  std::vector<double> translation_errors_m;       // one per pair, in pair order
  std::vector<std::size_t> pair_start_estimates;  // estimate index of each pair's first pose
};

// Error if association fails, delta is 0 (without a window) or no pair exists.
Result<RelativePoseError> relative_pose_error(const Trajectory3d& estimate, const Trajectory3d& reference,
                                              const RelativePoseErrorOptions& options = {});

}  // namespace cairn::mapping
