#include "cairn/mapping/slam2d/local_slam_2d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>

namespace cairn::mapping {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

LocalSlam2d::LocalSlam2d(const LocalSlam2dOptions& options)
    : options_(options), coarse_matcher_(options.coarse_matcher), fine_matcher_(options.fine_matcher) {
  // Validate the submap options now rather than at the first scan.
  Submap2d probe(Rigid2d::identity(), options.submaps);
}

std::vector<Eigen::Vector2d> LocalSlam2d::valid_points(const LaserScan2d& scan, float min_range_m, float max_range_m) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.is_valid(i)) continue;
    const float r = scan.ranges_m[i];
    if (r < min_range_m || r >= max_range_m) continue;
    points.push_back(scan.point_in_sensor(i));
  }
  return points;
}

std::vector<Eigen::Vector2d> LocalSlam2d::voxel_filter(const std::vector<Eigen::Vector2d>& points, double cell_m) {
  if (!(cell_m > 0.0)) return points;
  // The first point of every occupied cell, in input order: sort (cell, index) pairs instead of a hash
  // set (no allocation per point).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto ix = static_cast<std::int32_t>(std::floor(points[i].x() / cell_m));
    const auto iy = static_cast<std::int32_t>(std::floor(points[i].y() / cell_m));
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
                              static_cast<std::uint32_t>(iy);
    keyed[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> first;
  first.reserve(keyed.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    if (k == 0 || keyed[k].first != keyed[k - 1].first) first.push_back(keyed[k].second);
  }
  std::sort(first.begin(), first.end());
  std::vector<Eigen::Vector2d> out;
  out.reserve(first.size());
  for (const std::uint32_t i : first) out.push_back(points[i]);
  return out;
}

namespace {

// Sum of min(|Phi|, tau) over the points shifted by `shift`, unknown cells at tau; stops once it
// reaches `stop_at` (the caller only needs to know it is not better).
double clamped_tsdf_sum(const TsdfGrid2d& grid, const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& shift,
                        double stop_at) {
  const double tau = grid.truncation_distance_m();
  double score = 0.0;
  TsdfGrid2d::BlockCursor cursor;
  for (const Eigen::Vector2d& p : points) {
    const TsdfCell2d* c = grid.find(grid.cell_index(p + shift), cursor);
    score += (c != nullptr && c->weight > 0.0F) ? std::min(std::fabs(static_cast<double>(c->sdf_m)), tau) : tau;
    if (score >= stop_at) break;
  }
  return score;
}

}  // namespace

double LocalSlam2d::fit_m(const TsdfGrid2d& grid, const std::vector<Eigen::Vector2d>& points, const Rigid2d& T_map_sensor) {
  if (points.empty()) return grid.truncation_distance_m();
  std::vector<Eigen::Vector2d> in_map(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) in_map[k] = T_map_sensor * points[k];
  return clamped_tsdf_sum(grid, in_map, Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity()) /
         static_cast<double>(points.size());
}

Rigid2d LocalSlam2d::search_rotation(const TsdfGrid2d& grid, const std::vector<Eigen::Vector2d>& points,
                                     const Rigid2d& seed, double window_deg, double translation_window_m) const {
  const double step = std::max(options_.rotation_search_step_deg, 1e-3) * kDegToRad;
  const int angles = static_cast<int>(std::floor(window_deg * kDegToRad / step + 1e-9));
  // One coarse cell, in the wide search too: every other cell costs a quarter, but on csail (odometry
  // 0.16 m and 6 deg off per scan at the median) it lost scans: degraded ATE 0.19 -> 0.41 m (2026-12-25).
  const double t_step = grid.resolution_m();
  const int shifts = static_cast<int>(std::floor(translation_window_m / t_step + 1e-9));
  if (angles == 0 && shifts == 0) return seed;
  Rigid2d best = seed;
  double best_score = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> rotated(points.size());
  for (int a = -angles; a <= angles; ++a) {
    const Rigid2d candidate_rotation(seed.translation(), seed.angle_rad() + a * step);
    const Eigen::Matrix2d R = candidate_rotation.rotation_matrix();
    for (std::size_t k = 0; k < points.size(); ++k) rotated[k] = R * points[k] + candidate_rotation.translation();
    for (int ix = -shifts; ix <= shifts; ++ix) {
      for (int iy = -shifts; iy <= shifts; ++iy) {
        const Eigen::Vector2d shift(ix * t_step, iy * t_step);
        const double score = clamped_tsdf_sum(grid, rotated, shift, best_score);
        // Prefer the seed on ties (a, ix, iy closest to zero are visited in no special order, so
        // only a strictly better score replaces the best).
        const bool at_seed = a == 0 && ix == 0 && iy == 0;
        if (score < best_score || (at_seed && score <= best_score)) {
          best_score = score;
          best = Rigid2d(candidate_rotation.translation() + shift, candidate_rotation.angle_rad());
        }
      }
    }
  }
  return best;
}

std::optional<Rigid2d> LocalSlam2d::match_in_window(const Submap2d& submap, const std::vector<Eigen::Vector2d>& points,
                                                     const Rigid2d& seed, double window_deg,
                                                     double translation_window_m) const {
  Rigid2d estimate = search_rotation(submap.coarse(), points, seed, window_deg, translation_window_m);
  if (Result<TsdfScanMatch2d> coarse = coarse_matcher_.match(submap.coarse(), points, estimate)) {
    estimate = coarse->T_map_sensor;
  } else {
    return std::nullopt;
  }
  if (Result<TsdfScanMatch2d> fine = fine_matcher_.match(submap.fine(), points, estimate)) {
    estimate = fine->T_map_sensor;
  }
  const Rigid2d correction = seed.inverse() * estimate;
  // The window the search covered plus what the continuous refinement may add to it.
  const double max_angle_deg = options_.max_correction_deg + (window_deg - options_.rotation_search_window_deg);
  const double max_m = options_.max_correction_m + (translation_window_m - options_.translation_search_window_m);
  if (correction.translation().norm() > max_m ||
      std::fabs(wrap(correction.angle_rad())) > max_angle_deg * kDegToRad) {
    return std::nullopt;
  }
  return estimate;
}

Rigid2d LocalSlam2d::register_scan(const Submap2d& submap, const std::vector<Eigen::Vector2d>& points,
                                   const Rigid2d& seed_local, bool& matched) {
  matched = false;
  const Rigid2d seed = submap.T_local_submap().inverse() * seed_local;
  std::optional<Rigid2d> estimate =
      match_in_window(submap, points, seed, options_.rotation_search_window_deg, options_.translation_search_window_m);
  const bool wide = options_.wide_rotation_search_window_deg > options_.rotation_search_window_deg;
  const double tau = submap.coarse().truncation_distance_m();
  const double fit = !wide ? 0.0 : estimate ? fit_m(submap.coarse(), points, *estimate) : tau;
  if (wide && fit > options_.wide_search_min_fit_fraction * tau) {
    // A poor fit at the odometry's rotation: its rotation may be off by more than the narrow window
    // (an in-place turn, a slipping wheel); the wider search is kept only when it fits better.
    ++wide_searches_;
    if (std::optional<Rigid2d> w = match_in_window(submap, points, seed, options_.wide_rotation_search_window_deg,
                                                          std::max(options_.wide_translation_search_window_m,
                                                                   options_.translation_search_window_m))) {
      if (fit_m(submap.coarse(), points, *w) < options_.wide_search_max_fit_ratio * fit) {
        estimate = w;
        ++wide_adopted_;
      }
    }
  }
  if (!estimate) return seed_local;
  matched = true;
  return submap.T_local_submap() * *estimate;
}

LocalScanResult2d LocalSlam2d::add_scan(const LaserScan2d& scan, const Rigid2d& odometry_pose) {
  LocalScanResult2d out;
  ++scans_;
  const auto start = std::chrono::steady_clock::now();
  const Rigid2d odom_delta = last_odometry_ ? last_odometry_->inverse() * odometry_pose : Rigid2d::identity();
  const Rigid2d seed = scans_ == 1 ? Rigid2d::identity() : last_T_local_sensor_ * odom_delta;
  last_odometry_ = odometry_pose;

  const std::vector<Eigen::Vector2d> all_points = valid_points(scan, options_.min_range_m, options_.max_range_m);
  out.points_in_sensor = voxel_filter(all_points, options_.voxel_filter_m);
  out.T_local_sensor = seed;
  if (!active_.empty() && submaps_[active_.front()]->insertion_count() > 0 && !out.points_in_sensor.empty()) {
    out.T_local_sensor = register_scan(*submaps_[active_.front()], out.points_in_sensor, seed, out.matched);
    if (out.matched) ++matched_;
  }
  last_T_local_sensor_ = out.T_local_sensor;
  const auto matched_at = std::chrono::steady_clock::now();
  matching_time_s_ += std::chrono::duration<double>(matched_at - start).count();

  // Motion filter.
  bool insert = !last_inserted_pose_.has_value();
  if (!insert) {
    const Rigid2d moved = last_inserted_pose_->inverse() * out.T_local_sensor;
    insert = moved.translation().norm() >= options_.motion_filter.max_distance_m ||
             std::fabs(wrap(moved.angle_rad())) >= options_.motion_filter.max_angle_deg * kDegToRad ||
             (scan.stamp - last_inserted_stamp_).to_seconds() >= options_.motion_filter.max_time_s;
  }
  if (!insert || all_points.empty()) return out;
  out.inserted = true;
  last_inserted_pose_ = out.T_local_sensor;
  last_inserted_stamp_ = scan.stamp;
  if (active_.empty()) {
    submaps_.push_back(std::make_unique<Submap2d>(out.T_local_sensor, options_.submaps));
    active_.push_back(submaps_.size() - 1);
  }
  for (const std::size_t index : active_) {
    Submap2d& submap = *submaps_[index];
    submap.insert(all_points, out.T_local_sensor);
    out.insertions.push_back({index, submap.T_local_submap().inverse() * out.T_local_sensor});
  }
  while (!active_.empty() && submaps_[active_.front()]->finished()) {
    out.finished_submaps.push_back(active_.front());
    active_.erase(active_.begin());
  }
  const std::size_t half = std::max<std::size_t>(1, options_.submaps.insertions_per_submap / 2);
  if (active_.empty() || submaps_[active_.back()]->insertion_count() >= half) {
    submaps_.push_back(std::make_unique<Submap2d>(out.T_local_sensor, options_.submaps));
    active_.push_back(submaps_.size() - 1);
  }
  insertion_time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - matched_at).count();
  return out;
}

LocalSlam2dState LocalSlam2d::export_state() const {
  LocalSlam2dState s;
  s.active_submaps = active_;
  s.last_odometry = last_odometry_;
  s.last_T_local_sensor = last_T_local_sensor_;
  s.last_inserted_pose = last_inserted_pose_;
  s.last_inserted_stamp = last_inserted_stamp_;
  s.scans = scans_;
  s.matched_scans = matched_;
  return s;
}

void LocalSlam2d::restore(const LocalSlam2dState& state, std::vector<std::unique_ptr<Submap2d>> submaps) {
  submaps_ = std::move(submaps);
  active_ = state.active_submaps;
  last_odometry_ = state.last_odometry;
  last_T_local_sensor_ = state.last_T_local_sensor;
  last_inserted_pose_ = state.last_inserted_pose;
  last_inserted_stamp_ = state.last_inserted_stamp;
  scans_ = state.scans;
  matched_ = state.matched_scans;
}

}  // namespace cairn::mapping
