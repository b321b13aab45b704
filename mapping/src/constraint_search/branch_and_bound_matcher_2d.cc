#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace cairn::mapping {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

const BranchAndBoundMatcher2dOptions& validated(const BranchAndBoundMatcher2dOptions& o) {
  if (!(o.linear_search_window_m >= 0.0) || !(o.angular_search_window_deg >= 0.0) || !(o.angular_step_deg >= 0.0) ||
      o.depth < 1 || o.depth > 16 || !(o.max_mean_abs_tsdf_m > 0.0) || !(o.min_overlap_fraction >= 0.0) ||
      o.min_overlap_fraction > 1.0 || !(o.submap_probe_half_extent_m >= 0.0)) {
    throw std::invalid_argument(
        "BranchAndBoundMatcher2d: need windows >= 0, angular_step_deg >= 0, 1 <= depth <= 16, "
        "max_mean_abs_tsdf_m > 0, 0 <= min_overlap_fraction <= 1, submap_probe_half_extent_m >= 0");
  }
  return o;
}

CellBox2d required_bounds(const TsdfGrid2d& grid, const BranchAndBoundMatcher2dOptions& options) {
  const auto box = known_cell_bounds(grid, validated(options).submap_probe_half_extent_m);
  if (!box) throw std::invalid_argument("BranchAndBoundMatcher2d: the submap has no known cells");
  return *box;
}

std::vector<Eigen::Vector2d> finite_points(std::span<const Eigen::Vector2d> points) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    if (p.allFinite() && p.norm() < 1e6) out.push_back(p);
  }
  return out;
}

// One node of the search tree: rotation index, first cell shift, bound (or score at a leaf).
struct Candidate {
  int angle = 0;
  int dx = 0;
  int dy = 0;
  double bound = 0.0;
};

}  // namespace

struct BranchAndBoundMatcher2d::Window {
  Rigid2d center;  // sensor pose at shift (0, 0) and rotation index 0
  int min_dx = 0;
  int max_dx = 0;
  int min_dy = 0;
  int max_dy = 0;
  double step_rad = 0.0;  // rotation index k means center.angle + k * step_rad
  int min_k = 0;
  int max_k = 0;
};

BranchAndBoundMatcher2d::BranchAndBoundMatcher2d(const TsdfGrid2d& submap,
                                                 const BranchAndBoundMatcher2dOptions& options)
    : BranchAndBoundMatcher2d(submap, required_bounds(submap, options), options) {}

BranchAndBoundMatcher2d::BranchAndBoundMatcher2d(const TsdfGrid2d& submap, const CellBox2d& known_cells,
                                                 const BranchAndBoundMatcher2dOptions& options)
    : grid_(submap),
      options_(validated(options)),
      pyramid_(submap, known_cells, options.depth),
      refiner_(options.refinement) {}

namespace {

// Cartographer's choice: the step that moves the farthest point by about one cell.
double angular_step_rad(const BranchAndBoundMatcher2dOptions& options, std::span<const Eigen::Vector2d> points,
                        double resolution_m) {
  if (options.angular_step_deg > 0.0) return options.angular_step_deg * kDegToRad;
  double max_range = 0.0;
  for (const Eigen::Vector2d& p : points) max_range = std::max(max_range, p.norm());
  if (max_range < resolution_m) return std::numbers::pi / 4.0;
  const double c = 1.0 - resolution_m * resolution_m / (2.0 * max_range * max_range);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

Result<BranchAndBoundMatch2d> BranchAndBoundMatcher2d::match(std::span<const Eigen::Vector2d> points_in_sensor,
                                                             const Rigid2d& initial_T_submap_sensor) const {
  return match(points_in_sensor, initial_T_submap_sensor, options_.linear_search_window_m,
               options_.angular_search_window_deg);
}

Result<BranchAndBoundMatch2d> BranchAndBoundMatcher2d::match(std::span<const Eigen::Vector2d> points_in_sensor,
                                                             const Rigid2d& initial_T_submap_sensor,
                                                             double linear_search_window_m,
                                                             double angular_search_window_deg) const {
  if (!(linear_search_window_m >= 0.0) || !(angular_search_window_deg >= 0.0)) {
    return Error{"branch-and-bound matching: search windows must be >= 0"};
  }
  const std::vector<Eigen::Vector2d> points = finite_points(points_in_sensor);
  if (points.empty()) return Error{"branch-and-bound matching: no finite points"};
  Window w;
  w.center = initial_T_submap_sensor;
  const int cells = static_cast<int>(std::ceil(linear_search_window_m / pyramid_.resolution_m()));
  w.min_dx = w.min_dy = -cells;
  w.max_dx = w.max_dy = cells;
  w.step_rad = angular_step_rad(options_, points, pyramid_.resolution_m());
  const int n = static_cast<int>(std::ceil(angular_search_window_deg * kDegToRad / w.step_rad));
  w.min_k = -n;
  w.max_k = n;
  return search(points, w, false);
}

Result<BranchAndBoundMatch2d> BranchAndBoundMatcher2d::match_exhaustive(
    std::span<const Eigen::Vector2d> points_in_sensor, const Rigid2d& initial_T_submap_sensor) const {
  const std::vector<Eigen::Vector2d> points = finite_points(points_in_sensor);
  if (points.empty()) return Error{"exhaustive matching: no finite points"};
  Window w;
  w.center = initial_T_submap_sensor;
  const int cells = static_cast<int>(std::ceil(options_.linear_search_window_m / pyramid_.resolution_m()));
  w.min_dx = w.min_dy = -cells;
  w.max_dx = w.max_dy = cells;
  w.step_rad = angular_step_rad(options_, points, pyramid_.resolution_m());
  const int n = static_cast<int>(std::ceil(options_.angular_search_window_deg * kDegToRad / w.step_rad));
  w.min_k = -n;
  w.max_k = n;
  return search(points, w, true);
}

Result<BranchAndBoundMatch2d> BranchAndBoundMatcher2d::match_full_submap(
    std::span<const Eigen::Vector2d> points_in_sensor) const {
  const std::vector<Eigen::Vector2d> points = finite_points(points_in_sensor);
  if (points.empty()) return Error{"full-submap matching: no finite points"};
  const CellBox2d& box = pyramid_.box();
  const Eigen::Vector2i mid = (box.min + box.max) / 2;
  Window w;
  w.center = Rigid2d(mid.cast<double>() * pyramid_.resolution_m(), 0.0);
  w.min_dx = box.min.x() - mid.x();
  w.max_dx = box.max.x() - mid.x();
  w.min_dy = box.min.y() - mid.y();
  w.max_dy = box.max.y() - mid.y();
  // Whole circle in 2n equal steps no coarser than the derived one.
  const int n = static_cast<int>(std::ceil(std::numbers::pi / angular_step_rad(options_, points, pyramid_.resolution_m())));
  w.step_rad = std::numbers::pi / n;
  w.min_k = -n;
  w.max_k = n - 1;
  return search(points, w, false);
}

Result<BranchAndBoundMatch2d> BranchAndBoundMatcher2d::search(std::span<const Eigen::Vector2d> points,
                                                              const Window& w, bool exhaustive) const {
  const double r = pyramid_.resolution_m();
  // The scan rotated (and placed at the window centre) once per angle.
  std::vector<std::vector<Eigen::Vector2i>> scans;
  scans.reserve(static_cast<std::size_t>(w.max_k - w.min_k + 1));
  for (int k = w.min_k; k <= w.max_k; ++k) {
    scans.push_back(discretize_scan(points, Rigid2d(w.center.translation(), w.center.angle_rad() + k * w.step_rad), r));
  }

  BranchAndBoundMatch2d out;
  out.angular_step_rad = w.step_rad;
  std::optional<Candidate> best;
  double best_score = std::numeric_limits<double>::infinity();
  const auto evaluate = [&](int angle, int dx, int dy, int height) {
    ++out.nodes_visited;
    if (height == 0) ++out.leaves_evaluated;
    const std::vector<Eigen::Vector2i>& cells = scans[static_cast<std::size_t>(angle)];
    // A node whose bound reaches the best leaf so far is pruned whatever its exact bound (best_score
    // only falls), so the sum may stop there; the exhaustive reference scores every leaf in full.
    const double bound = exhaustive ? mean_pyramid_value(pyramid_, height, cells, {dx, dy})
                                    : mean_pyramid_value_below(pyramid_, height, cells, {dx, dy}, best_score);
    return Candidate{angle, dx, dy, bound};
  };
  const int angles = static_cast<int>(scans.size());

  if (exhaustive) {
    for (int a = 0; a < angles; ++a) {
      for (int dx = w.min_dx; dx <= w.max_dx; ++dx) {
        for (int dy = w.min_dy; dy <= w.max_dy; ++dy) {
          const Candidate c = evaluate(a, dx, dy, 0);
          if (c.bound < best_score) {
            best_score = c.bound;
            best = c;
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
      for (int dx = w.min_dx; dx <= w.max_dx; dx += top_step) {
        for (int dy = w.min_dy; dy <= w.max_dy; dy += top_step) roots.push_back(evaluate(a, dx, dy, top));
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
      std::array<Candidate, 4> children;
      std::size_t count = 0;
      for (const int ox : {0, half}) {
        for (const int oy : {0, half}) {
          if (node.dx + ox > w.max_dx || node.dy + oy > w.max_dy) continue;
          children[count++] = evaluate(node.angle, node.dx + ox, node.dy + oy, height - 1);
        }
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
  const Eigen::Vector2d shift(best->dx * r, best->dy * r);
  out.T_submap_sensor_discrete =
      Rigid2d(w.center.translation() + shift, w.center.angle_rad() + (w.min_k + best->angle) * w.step_rad);
  out.T_submap_sensor = out.T_submap_sensor_discrete;
  out.score = best_score;
  std::size_t known = 0;
  for (const Eigen::Vector2i& c : scans[static_cast<std::size_t>(best->angle)]) {
    known += pyramid_.known(c + Eigen::Vector2i(best->dx, best->dy)) ? 1 : 0;
  }
  out.overlap_fraction = static_cast<double>(known) / static_cast<double>(points.size());
  finish(points, out, w.step_rad);
  return out;
}

void BranchAndBoundMatcher2d::finish(std::span<const Eigen::Vector2d> points, BranchAndBoundMatch2d& m,
                                     double step_rad) const {
  m.accepted = m.score <= options_.max_mean_abs_tsdf_m && m.overlap_fraction >= options_.min_overlap_fraction;
  if (!m.accepted || !options_.refine) return;
  const Result<TsdfScanMatch2d> refined = refiner_.match(grid_, points, m.T_submap_sensor_discrete);
  if (!refined.ok()) return;
  const Rigid2d delta = m.T_submap_sensor_discrete.inverse() * refined->T_map_sensor;
  // The continuous matcher's basin is about one truncation distance; a larger jump means it slid off.
  if (delta.translation().norm() > grid_.truncation_distance_m() ||
      std::fabs(delta.angle_rad()) > std::max(2.0 * step_rad, 1.0 * kDegToRad)) {
    return;
  }
  m.T_submap_sensor = refined->T_map_sensor;
  m.refined = true;
}

}  // namespace cairn::mapping
