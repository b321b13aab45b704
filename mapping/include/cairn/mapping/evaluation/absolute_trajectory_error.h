#pragma once
// Absolute trajectory error (Sturm et al. 2012): associate estimate and reference poses, align the
// estimated positions to the reference rigidly (SE(2) or SE(3), see trajectory_alignment.h), then the
// per-pose error is |p_ref - T p_est| (metres) and the heading error the angle of R_ref^-1 T R_est
// (degrees).

#include <cstddef>
#include <utility>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/evaluation/error_statistics.h"
#include "cairn/mapping/evaluation/trajectory_alignment.h"
#include "cairn/mapping/evaluation/trajectory_association.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"

namespace cairn::mapping {

struct AbsoluteTrajectoryErrorOptions {
  AssociationOptions association;
  AlignmentKind alignment = AlignmentKind::kSe2;
};

struct AbsoluteTrajectoryError {
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;
  Rigid3d T_reference_estimate;     // the alignment applied
  std::size_t unmatched = 0;        // estimated poses without a reference pose (by stamp)
  TrajectoryAssociation association = TrajectoryAssociation::kByIndex;
  std::vector<double> translation_errors_m;  // one per associated pose, estimate order
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (estimate, reference) index of each of those errors
};

Result<AbsoluteTrajectoryError> absolute_trajectory_error(const Trajectory3d& estimate, const Trajectory3d& reference,
                                                          const AbsoluteTrajectoryErrorOptions& options = {});

// Angle of a rotation in degrees, in [0, 180].
double rotation_angle_deg(const Eigen::Quaterniond& rotation);

}  // namespace cairn::mapping
