#pragma once
// Evaluates a ProbabilityGrid3d at a point whose coordinates may be Ceres Jets (the chain rule of
// tsdf_differentiable_sample.h: value and gradient of the trilinear cell at the scalar part, the
// derivative part is the gradient times the point's derivative part).

#include <Eigen/Core>

#include "cairn/mapping/probability3d/probability_grid_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_differentiable_sample.h"

namespace cairn::mapping {

template <typename T>
T sample_probability(const ProbabilityGrid3d& grid, const Eigen::Matrix<T, 3, 1>& point) {
  const Eigen::Vector3d at(scalar_part(point.x()), scalar_part(point.y()), scalar_part(point.z()));
  const ProbabilitySample3d s = grid.interpolate(at);
  return T(s.probability) + T(s.gradient.x()) * (point.x() - T(at.x())) + T(s.gradient.y()) * (point.y() - T(at.y())) +
         T(s.gradient.z()) * (point.z() - T(at.z()));
}

}  // namespace cairn::mapping
