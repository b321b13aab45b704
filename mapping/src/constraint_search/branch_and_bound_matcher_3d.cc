#include "cairn/mapping/constraint_search/branch_and_bound_matcher_3d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

namespace cairn::mapping {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

const BranchAndBoundMatcher3dOptions& validated(const MultiResolutionTsdf3d& map, const BranchAndBoundMatcher3dOptions& o) {
  if (o.map_level < 0 || o.map_level >= map.level_count() || !(o.linear_search_window_xy_m >= 0.0) ||
      !(o.linear_search_window_z_m >= 0.0) || !(o.angular_search_window_deg >= 0.0) || !(o.angular_step_deg >= 0.0) ||
      o.depth < 1 || o.depth > 12 || !(o.max_mean_abs_tsdf_m > 0.0) || !(o.min_overlap_fraction >= 0.0) ||
      o.min_overlap_fraction > 1.0 || !(o.max_verified_rms_m >= 0.0) || !(o.min_verified_fraction >= 0.0) ||
      o.min_verified_fraction > 1.0) {
    throw std::invalid_argument(
        "BranchAndBoundMatcher3d: need 0 <= map_level < level_count, windows >= 0, angular_step_deg >= 0, "
        "1 <= depth <= 12, max_mean_abs_tsdf_m > 0, 0 <= min_overlap_fraction <= 1, max_verified_rms_m >= 0, "
        "0 <= min_verified_fraction <= 1");
  }
  return o;
}

MinAbsTsdfPyramid3d required_pyramid(const MultiResolutionTsdf3d& map, const BranchAndBoundMatcher3dOptions& options) {
  MinAbsTsdfPyramid3d pyramid(map.level(validated(map, options).map_level), options.depth);
  if (pyramid.empty()) throw std::invalid_argument("BranchAndBoundMatcher3d: the map level has no voxel near a surface");
  return pyramid;
}

std::vector<Eigen::Vector3d> finite_points(std::span<const Eigen::Vector3d> points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    if (p.allFinite() && p.norm() < 1e6) out.push_back(p);
  }
  return out;
}

// One node of the search tree: rotation index, first voxel shift, bound (or score at a leaf).
struct Candidate {
  int angle = 0;
  Eigen::Vector3i shift = Eigen::Vector3i::Zero();
  double bound = 0.0;
};

Eigen::Quaterniond yaw(double angle_rad) { return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ())); }

}  // namespace

struct BranchAndBoundMatcher3d::Window {
  Rigid3d center;  // sensor pose at shift (0, 0, 0) and rotation index 0
  Eigen::Vector3i min_shift = Eigen::Vector3i::Zero();
  Eigen::Vector3i max_shift = Eigen::Vector3i::Zero();
  double step_rad = 0.0;  // rotation index k means R_z(k * step_rad) * center.rotation()
  int min_k = 0;
  int max_k = 0;
};

BranchAndBoundMatcher3d::BranchAndBoundMatcher3d(const MultiResolutionTsdf3d& map,
                                                 const BranchAndBoundMatcher3dOptions& options)
    : map_(map), options_(options), pyramid_(required_pyramid(map, options)), refiner_(options.refinement) {}

namespace {

// Cartographer's choice: the yaw step that moves the farthest point by about one voxel. Yaw moves a
// point by its horizontal distance from the sensor, measured in the gravity-aligned submap frame.
double angular_step_rad(const BranchAndBoundMatcher3dOptions& options, std::span<const Eigen::Vector3d> points,
                        const Eigen::Quaterniond& initial_rotation, double resolution_m) {
  if (options.angular_step_deg > 0.0) return options.angular_step_deg * kDegToRad;
  double max_range = 0.0;
  for (const Eigen::Vector3d& p : points) max_range = std::max(max_range, (initial_rotation * p).head<2>().norm());
  if (max_range < resolution_m) return std::numbers::pi / 4.0;
  const double c = 1.0 - resolution_m * resolution_m / (2.0 * max_range * max_range);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

Result<BranchAndBoundMatch3d> BranchAndBoundMatcher3d::match(std::span<const Eigen::Vector3d> points_in_sensor,
                                                             const Rigid3d& initial_T_submap_sensor) const {
  return match(points_in_sensor, initial_T_submap_sensor, options_.linear_search_window_xy_m,
               options_.linear_search_window_z_m, options_.angular_search_window_deg);
}

Result<BranchAndBoundMatch3d> BranchAndBoundMatcher3d::match(std::span<const Eigen::Vector3d> points_in_sensor,
                                                             const Rigid3d& initial_T_submap_sensor,
                                                             double linear_search_window_xy_m,
                                                             double linear_search_window_z_m,
                                                             double angular_search_window_deg) const {
  if (!(linear_search_window_xy_m >= 0.0) || !(linear_search_window_z_m >= 0.0) || !(angular_search_window_deg >= 0.0)) {
    return Error{"3D branch-and-bound matching: search windows must be >= 0"};
  }
  const std::vector<Eigen::Vector3d> points = finite_points(points_in_sensor);
  if (points.empty()) return Error{"3D branch-and-bound matching: no finite points"};
  const double r = pyramid_.resolution_m();
  Window w;
  w.center = initial_T_submap_sensor;
  const int xy = static_cast<int>(std::ceil(linear_search_window_xy_m / r));
  const int z = static_cast<int>(std::ceil(linear_search_window_z_m / r));
  w.min_shift = Eigen::Vector3i(-xy, -xy, -z);
  w.max_shift = Eigen::Vector3i(xy, xy, z);
  w.step_rad = angular_step_rad(options_, points, initial_T_submap_sensor.rotation(), r);
  const int n = static_cast<int>(std::ceil(angular_search_window_deg * kDegToRad / w.step_rad));
  w.min_k = -n;
  w.max_k = n;
  return search(points, w, false);
}

Result<BranchAndBoundMatch3d> BranchAndBoundMatcher3d::match_exhaustive(
    std::span<const Eigen::Vector3d> points_in_sensor, const Rigid3d& initial_T_submap_sensor) const {
  const std::vector<Eigen::Vector3d> points = finite_points(points_in_sensor);
  if (points.empty()) return Error{"3D exhaustive matching: no finite points"};
  const double r = pyramid_.resolution_m();
  Window w;
  w.center = initial_T_submap_sensor;
  const int xy = static_cast<int>(std::ceil(options_.linear_search_window_xy_m / r));
  const int z = static_cast<int>(std::ceil(options_.linear_search_window_z_m / r));
  w.min_shift = Eigen::Vector3i(-xy, -xy, -z);
  w.max_shift = Eigen::Vector3i(xy, xy, z);
  w.step_rad = angular_step_rad(options_, points, initial_T_submap_sensor.rotation(), r);
  const int n = static_cast<int>(std::ceil(options_.angular_search_window_deg * kDegToRad / w.step_rad));
  w.min_k = -n;
  w.max_k = n;
  return search(points, w, true);
}

Result<BranchAndBoundMatch3d> BranchAndBoundMatcher3d::search(std::span<const Eigen::Vector3d> points,
                                                              const Window& w, bool exhaustive) const {
  const double r = pyramid_.resolution_m();
  // The scan rotated about the sensor position (and placed at the window centre) once per angle.
  std::vector<std::vector<Eigen::Vector3i>> scans;
  scans.reserve(static_cast<std::size_t>(w.max_k - w.min_k + 1));
  for (int k = w.min_k; k <= w.max_k; ++k) {
    const Rigid3d pose(w.center.translation(), yaw(k * w.step_rad) * w.center.rotation());
    scans.push_back(discretize_scan(points, pose, r));
    sort_by_block(scans.back());
  }

  BranchAndBoundMatch3d out;
  out.angular_step_rad = w.step_rad;
  std::optional<Candidate> best;
  double best_score = std::numeric_limits<double>::infinity();
  const auto evaluate = [&](int angle, const Eigen::Vector3i& shift, int height) {
    ++out.nodes_visited;
    if (height == 0) ++out.leaves_evaluated;
    const std::vector<Eigen::Vector3i>& voxels = scans[static_cast<std::size_t>(angle)];
    // A node whose bound reaches the best leaf so far is pruned whatever its exact bound (best_score
    // only falls), so the sum may stop there; the exhaustive reference scores every leaf in full.
    const double bound = exhaustive ? pyramid_.mean_value(height, voxels, shift)
                                    : pyramid_.mean_value_below(height, voxels, shift, best_score);
    return Candidate{angle, shift, bound};
  };
  const int angles = static_cast<int>(scans.size());

  if (exhaustive) {
    for (int a = 0; a < angles; ++a) {
      for (int dx = w.min_shift.x(); dx <= w.max_shift.x(); ++dx) {
        for (int dy = w.min_shift.y(); dy <= w.max_shift.y(); ++dy) {
          for (int dz = w.min_shift.z(); dz <= w.max_shift.z(); ++dz) {
            const Candidate c = evaluate(a, Eigen::Vector3i(dx, dy, dz), 0);
            if (c.bound < best_score) {
              best_score = c.bound;
              best = c;
            }
          }
        }
      }
    }
  } else {
    if (options_.prune_with_acceptance_threshold) {
      best_score = std::nextafter(options_.max_mean_abs_tsdf_m, std::numeric_limits<double>::infinity());
    }
    const int top = pyramid_.num_heights() - 1;
    const int top_step = 1 << top;
    std::vector<Candidate> roots;
    for (int a = 0; a < angles; ++a) {
      for (int dx = w.min_shift.x(); dx <= w.max_shift.x(); dx += top_step) {
        for (int dy = w.min_shift.y(); dy <= w.max_shift.y(); dy += top_step) {
          for (int dz = w.min_shift.z(); dz <= w.max_shift.z(); dz += top_step) {
            roots.push_back(evaluate(a, Eigen::Vector3i(dx, dy, dz), top));
          }
        }
      }
    }
    const auto by_bound = [](const Candidate& x, const Candidate& y) { return x.bound < y.bound; };
    std::stable_sort(roots.begin(), roots.end(), by_bound);
    // Depth first; a node whose bound is not below the best leaf so far cannot hold a better one.
    const auto descend = [&](const auto& self, const Candidate& node, int height) -> void {
      if (!(node.bound < best_score)) return;
      if (height == 0) {
        best_score = node.bound;
        best = node;
        return;
      }
      const int half = 1 << (height - 1);
      std::array<Candidate, 8> children;
      std::size_t count = 0;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3i shift =
            node.shift + Eigen::Vector3i((corner & 1) != 0 ? half : 0, (corner & 2) != 0 ? half : 0,
                                         (corner & 4) != 0 ? half : 0);
        if ((shift.array() > w.max_shift.array()).any()) continue;
        children[count++] = evaluate(node.angle, shift, height - 1);
      }
      std::stable_sort(children.begin(), children.begin() + static_cast<std::ptrdiff_t>(count), by_bound);
      for (std::size_t i = 0; i < count; ++i) self(self, children[i], height - 1);
    };
    for (const Candidate& root : roots) {
      if (!(root.bound < best_score)) break;  // sorted: no later root can beat the best leaf either
      descend(descend, root, top);
    }
  }

  if (!best) {
    out.score = std::numeric_limits<double>::infinity();
    out.T_submap_sensor = out.T_submap_sensor_discrete = w.center;
    return out;
  }
  out.T_submap_sensor_discrete =
      Rigid3d(w.center.translation() + best->shift.cast<double>() * r,
              yaw((w.min_k + best->angle) * w.step_rad) * w.center.rotation());
  out.T_submap_sensor = out.T_submap_sensor_discrete;
  out.score = best_score;
  const TsdfGrid3d& grid = map_.level(options_.map_level);
  std::size_t known = 0;
  for (const Eigen::Vector3i& v : scans[static_cast<std::size_t>(best->angle)]) {
    const TsdfVoxel* voxel = grid.find(v + best->shift);
    known += voxel != nullptr && voxel->weight > 0.0F ? 1 : 0;
  }
  out.overlap_fraction = static_cast<double>(known) / static_cast<double>(points.size());
  finish(points, out, w.step_rad);
  return out;
}

void BranchAndBoundMatcher3d::finish(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& m,
                                     double step_rad) const {
  m.accepted = m.score <= options_.max_mean_abs_tsdf_m && m.overlap_fraction >= options_.min_overlap_fraction;
  if (!m.accepted) return;
  if (options_.refine) refine(points, m, step_rad);
  if (options_.max_verified_rms_m > 0.0) verify(points, m);
}

void BranchAndBoundMatcher3d::refine(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& m,
                                     double step_rad) const {
  const Result<TsdfScanMatch3d> refined = refiner_.match(map_, points, m.T_submap_sensor_discrete);
  if (!refined.ok()) return;
  const Rigid3d delta = m.T_submap_sensor_discrete.inverse() * refined->T_map_sensor;
  const double delta_angle = Eigen::AngleAxisd(delta.rotation()).angle();
  // The continuous matcher's basin is about one truncation distance; a larger jump means it slid off.
  if (delta.translation().norm() > map_.level(options_.map_level).truncation_distance_m() ||
      std::fabs(delta_angle) > std::max(2.0 * step_rad, 1.0 * kDegToRad)) {
    return;
  }
  m.T_submap_sensor = refined->T_map_sensor;
  m.refined = true;
}

void BranchAndBoundMatcher3d::verify(std::span<const Eigen::Vector3d> points, BranchAndBoundMatch3d& m) const {
  double sum_squared = 0.0;
  std::size_t valid = 0;
  for (const Eigen::Vector3d& p : points) {
    const auto sample = map_.interpolate(m.T_submap_sensor * p);
    if (!sample) continue;
    sum_squared += sample->sample.sdf_m * sample->sample.sdf_m;
    ++valid;
  }
  m.verified = true;
  m.verified_fraction = static_cast<double>(valid) / static_cast<double>(points.size());
  m.verified_rms_m = valid > 0 ? std::sqrt(sum_squared / static_cast<double>(valid)) : std::numeric_limits<double>::infinity();
  m.accepted = m.verified_rms_m <= options_.max_verified_rms_m && m.verified_fraction >= options_.min_verified_fraction;
}

}  // namespace cairn::mapping
