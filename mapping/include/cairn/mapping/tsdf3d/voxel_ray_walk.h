#pragma once
// Exact voxel traversal of a segment (Amanatides & Woo 1987): visits every voxel the segment
// origin + t * dir, t in [t_begin, t_end], passes through, in order. `visit(index)` is called once per
// voxel. dir must be a unit vector; resolution > 0.

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace cairn::mapping {

template <typename Visitor>
void walk_voxels(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_begin, double t_end,
                 double resolution_m, Visitor&& visit) {
  if (!(t_end >= t_begin)) return;
  const Eigen::Vector3d start = origin + t_begin * dir;
  Eigen::Vector3i voxel(static_cast<int>(std::floor(start.x() / resolution_m)),
                        static_cast<int>(std::floor(start.y() / resolution_m)),
                        static_cast<int>(std::floor(start.z() / resolution_m)));
  int step[3];
  double t_max[3];
  double t_delta[3];
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] > 0.0) {
      step[a] = 1;
      t_max[a] = t_begin + ((voxel[a] + 1) * resolution_m - start[a]) / dir[a];
      t_delta[a] = resolution_m / dir[a];
    } else if (dir[a] < 0.0) {
      step[a] = -1;
      t_max[a] = t_begin + (voxel[a] * resolution_m - start[a]) / dir[a];
      t_delta[a] = -resolution_m / dir[a];
    } else {
      step[a] = 0;
      t_max[a] = kInfinity;
      t_delta[a] = kInfinity;
    }
  }
  // A segment crosses at most this many voxels; guards against NaN-driven endless loops.
  const double length = t_end - t_begin;
  const int max_steps = static_cast<int>(3.0 * (length / resolution_m + 2.0));
  for (int n = 0; n <= max_steps; ++n) {
    visit(static_cast<const Eigen::Vector3i&>(voxel));
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > t_end) return;
    voxel[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace cairn::mapping
