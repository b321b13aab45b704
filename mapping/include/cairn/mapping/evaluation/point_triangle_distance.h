#pragma once
// Exact Euclidean distance from a point to a solid triangle (interior, edges and vertices), by the
// Voronoi-region classification of Ericson, Real-Time Collision Detection (2005) §5.1.5: the closest
// point is a vertex, a point on an edge, or the orthogonal projection into the face. Degenerate
// (collinear or coincident) triangles fall back to the nearest of their three edges. Pure functions.

#include <Eigen/Core>

namespace cairn::mapping {

// Closest point of triangle (a, b, c) to p.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c);

// |p - closest_point_on_triangle(p, a, b, c)|, same unit as the inputs.
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

}  // namespace cairn::mapping
