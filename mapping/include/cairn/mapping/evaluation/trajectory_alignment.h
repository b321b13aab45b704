#pragma once
// Rigid alignment of two corresponding point sets (the positions of an estimated trajectory and of its
// reference), least squares without scale (Horn 1987 / Umeyama 1991): T minimising
// sum_i |ref_i - T est_i|^2. SE(3) solves rotation and translation in space; SE(2) only a rotation
// about z and a translation in x, y (planar trajectories, z untouched). Pure function.

#include <span>

#include <Eigen/Core>

#include "cairn/core/result.h"
#include "cairn/core/transform.h"

namespace cairn::mapping {

enum class AlignmentKind { kNone, kSe2, kSe3 };

// Returns T_reference_estimate. Error if the sizes differ or there are fewer than 2 points (SE(2)) or
// 3 points (SE(3)). kNone returns the identity.
Result<Rigid3d> align_positions(std::span<const Eigen::Vector3d> estimate, std::span<const Eigen::Vector3d> reference,
                                AlignmentKind kind);

}  // namespace cairn::mapping
