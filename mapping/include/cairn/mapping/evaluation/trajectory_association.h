#pragma once
// Pairs the poses of an estimated trajectory with those of a reference (ground truth) before ATE or
// RPE. By index: pose i with pose i (sizes must match; for logs whose stamps are missing or quantised).
// By stamp: every estimated pose with the reference pose of nearest stamp within a tolerance
// (reference stamps must be unique; unmatched estimates are dropped and counted).
// Automatic: by index when the sizes match, otherwise by stamp.

#include <cstddef>
#include <utility>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"

namespace cairn::mapping {

enum class TrajectoryAssociation { kAutomatic, kByIndex, kByStamp };

struct AssociationOptions {
  TrajectoryAssociation mode = TrajectoryAssociation::kAutomatic;
  Duration stamp_tolerance = Duration::milliseconds(20);
};

struct AssociatedPoses {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (estimate index, reference index), estimate order
  std::size_t unmatched = 0;
  TrajectoryAssociation used = TrajectoryAssociation::kByIndex;
};

// Error if either trajectory is empty, sizes differ (by index), or no pose matches (by stamp).
Result<AssociatedPoses> associate_trajectories(const Trajectory3d& estimate, const Trajectory3d& reference,
                                               const AssociationOptions& options = {});

}  // namespace cairn::mapping
