#pragma once
// Evaluates a multi-resolution TSDF at a point whose coordinates may be Ceres Jets, for automatic
// differentiation through the map lookup: the value and gradient come from the trilinear
// interpolation at the point's scalar part, the derivative part is the gradient times the point's
// derivative part (first-order chain rule, exact for trilinear cells away from cell faces).
// Works for double and for any type with a public scalar member `a` (ceres::Jet), without including
// Ceres here.

#include <type_traits>

#include <Eigen/Core>

#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"

namespace cairn::mapping {

template <typename T>
double scalar_part(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return x.a;
  }
}

// False (and `sdf` untouched) when no level of the map is valid at the point.
template <typename T>
bool sample_tsdf(const MultiResolutionTsdf3d& map, const Eigen::Matrix<T, 3, 1>& point, T& sdf, int* level = nullptr) {
  const Eigen::Vector3d at(scalar_part(point.x()), scalar_part(point.y()), scalar_part(point.z()));
  const auto s = map.interpolate(at);
  if (!s) return false;
  sdf = T(s->sample.sdf_m) + T(s->sample.gradient.x()) * (point.x() - T(at.x())) +
        T(s->sample.gradient.y()) * (point.y() - T(at.y())) + T(s->sample.gradient.z()) * (point.z() - T(at.z()));
  if (level != nullptr) *level = s->level;
  return true;
}

}  // namespace cairn::mapping
