// Branch-and-bound vs exhaustive TSDF constraint search (thesis 5.6.2) on a synthetic room: the same
// window (+-3 m, +-30 degrees, 0.05 m cells, rotation step derived from the scan's range), the
// same scan. Counters: nodes whose bound or score was evaluated, leaves scored, final score.
//
// The scene is analytic: walls are segments, the grid holds the signed distance to the nearest wall
// within the truncation band, and the scan samples the walls within range of the sensor (no
// occlusion).
//
// The 3D cases (BM_*3d) build a two-level TSDF (0.1 m / 0.3 m voxels) of an 80 m x 60 m x 10 m hall
// with pillars and crates by inserting simulated 32-ring scans from 35 stops of a lawnmower drive, then match a
// thinned scan displaced by (1.23, -0.77, 0.14) m and 6.3 degrees of yaw: B&B against exhaustive
// search on the same small window, B&B alone on the default window, and the pyramid precomputation
// (time, stored blocks, bytes).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/transform.h"
#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"
#include "cairn/mapping/constraint_search/branch_and_bound_matcher_3d.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"

namespace {

using cairn::Rigid2d;
using cairn::mapping::BranchAndBoundMatch2d;
using cairn::mapping::BranchAndBoundMatcher2d;
using cairn::mapping::BranchAndBoundMatcher2dOptions;
using cairn::mapping::TsdfGrid2d;

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

double distance_to(const Segment& s, const Eigen::Vector2d& p) {
  const Eigen::Vector2d e = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (s.a + t * e - p).norm();
}

struct Box {
  Eigen::Vector2d min;
  Eigen::Vector2d max;
  bool contains(const Eigen::Vector2d& p) const { return (p.array() > min.array()).all() && (p.array() < max.array()).all(); }
};

// 16 m x 12 m hall with three pillars and three wall stubs.
const Box kHall{{-8.0, -6.0}, {8.0, 6.0}};
const std::vector<Box> kPillars{{{-4.0, -2.0}, {-3.4, -1.4}}, {{2.0, 1.0}, {2.6, 2.2}}, {{4.5, -4.0}, {5.5, -3.2}}};

std::vector<Segment> hall_walls() {
  std::vector<Segment> w;
  for (const Box& b : std::vector<Box>{kHall, kPillars[0], kPillars[1], kPillars[2]}) {
    w.push_back({b.min, {b.max.x(), b.min.y()}});
    w.push_back({{b.max.x(), b.min.y()}, b.max});
    w.push_back({b.max, {b.min.x(), b.max.y()}});
    w.push_back({{b.min.x(), b.max.y()}, b.min});
  }
  w.push_back({{-1.0, 6.0}, {-1.0, 2.5}});
  w.push_back({{-8.0, 0.5}, {-5.5, 0.5}});
  w.push_back({{3.0, -6.0}, {3.0, -4.5}});
  return w;
}

// Negative inside solid matter (outside the hall, inside a pillar); the stubs stay unsigned.
bool in_free_space(const Eigen::Vector2d& p) {
  if (!kHall.contains(p)) return false;
  for (const Box& b : kPillars) {
    if (b.contains(p)) return false;
  }
  return true;
}

struct Scene {
  std::vector<Segment> walls = hall_walls();
  TsdfGrid2d grid{{0.05, 0.15}};
  std::vector<Eigen::Vector2d> points_in_sensor;
  Rigid2d truth{{0.8, -0.5}, 0.4};
  Rigid2d guess{{0.8 + 1.23, -0.5 - 0.77}, 0.4 + 12.3 * std::numbers::pi / 180.0};

  Scene() {
    const double tau = grid.truncation_distance_m();
    const double r = grid.resolution_m();
    for (int y = static_cast<int>(-6.5 / r); y <= static_cast<int>(6.5 / r); ++y) {
      for (int x = static_cast<int>(-8.5 / r); x <= static_cast<int>(8.5 / r); ++x) {
        const Eigen::Vector2d c = grid.cell_center({x, y});
        double d = tau;
        for (const Segment& s : walls) d = std::min(d, distance_to(s, c));
        grid.cell({x, y}) = {static_cast<float>(in_free_space(c) ? d : -d), 1.0F};
      }
    }
    const Rigid2d sensor_T_map = truth.inverse();
    for (const Segment& s : walls) {
      const int samples = static_cast<int>((s.b - s.a).norm() / 0.08);
      for (int i = 0; i <= samples; ++i) {
        const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(i) / std::max(samples, 1));
        if ((p - truth.translation()).norm() < 10.0) points_in_sensor.push_back(sensor_T_map * p);
      }
    }
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

BranchAndBoundMatcher2dOptions window(bool refine, bool prune_with_threshold) {
  BranchAndBoundMatcher2dOptions o;
  o.linear_search_window_m = 3.0;
  o.angular_search_window_deg = 30.0;
  o.refine = refine;
  o.prune_with_acceptance_threshold = prune_with_threshold;
  return o;
}

void report(benchmark::State& state, const BranchAndBoundMatch2d& m) {
  state.counters["nodes_visited"] = static_cast<double>(m.nodes_visited);
  state.counters["leaves"] = static_cast<double>(m.leaves_evaluated);
  state.counters["score_m"] = m.score;
  state.counters["accepted"] = m.accepted ? 1.0 : 0.0;
  state.counters["refined"] = m.refined ? 1.0 : 0.0;
  state.counters["error_m"] = (m.T_submap_sensor.translation() - scene().truth.translation()).norm();
  state.counters["points"] = static_cast<double>(scene().points_in_sensor.size());
}

void BM_BranchAndBound(benchmark::State& state) {
  const BranchAndBoundMatcher2d matcher(scene().grid, window(state.range(0) != 0, state.range(1) != 0));
  BranchAndBoundMatch2d last;
  for (auto _ : state) {
    auto m = matcher.match(scene().points_in_sensor, scene().guess);
    benchmark::DoNotOptimize(m);
    last = m.value();
  }
  report(state, last);
}
// (refine, prune with the acceptance threshold)
BENCHMARK(BM_BranchAndBound)->Args({0, 1})->Args({1, 1})->Args({0, 0})->Unit(benchmark::kMillisecond);

void BM_Exhaustive(benchmark::State& state) {
  const BranchAndBoundMatcher2d matcher(scene().grid, window(false, false));
  BranchAndBoundMatch2d last;
  for (auto _ : state) {
    auto m = matcher.match_exhaustive(scene().points_in_sensor, scene().guess);
    benchmark::DoNotOptimize(m);
    last = m.value();
  }
  report(state, last);
}
BENCHMARK(BM_Exhaustive)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_PyramidPrecomputation(benchmark::State& state) {
  for (auto _ : state) {
    const BranchAndBoundMatcher2d matcher(scene().grid, window(false, true));
    benchmark::DoNotOptimize(&matcher);
  }
}
BENCHMARK(BM_PyramidPrecomputation)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// 3D

using cairn::Rigid3d;
using cairn::mapping::BranchAndBoundMatch3d;
using cairn::mapping::BranchAndBoundMatcher3d;
using cairn::mapping::BranchAndBoundMatcher3dOptions;
using cairn::mapping::MultiResolutionTsdf3d;
using cairn::mapping::TsdfRangeInserter3d;

struct Box3 {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
};

// Entry and exit distances of the ray o + t d through the box (entry > exit: no hit).
std::pair<double, double> slab(const Box3& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double enter = -std::numeric_limits<double>::infinity();
  double exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double t0 = (b.min[a] - o[a]) / d[a];
    double t1 = (b.max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0);
    exit = std::min(exit, t1);
  }
  return {enter, exit};
}

// 80 m x 60 m x 10 m hall, a 10 m grid of 0.8 m pillars and a few crates of different sizes.
struct Hall3d {
  Box3 inside{{-40.0, -30.0, 0.0}, {40.0, 30.0, 10.0}};
  std::vector<Box3> solids;
  Hall3d() {
    for (int i = -3; i <= 3; ++i) {
      for (int j = -2; j <= 2; ++j) {
        const Eigen::Vector3d c(10.0 * i + 1.3 * j, 10.0 * j - 0.7 * i, 0.0);
        solids.push_back({c - Eigen::Vector3d(0.4, 0.4, 0.0), c + Eigen::Vector3d(0.4, 0.4, 10.0)});
      }
    }
    solids.push_back({{3.0, 2.0, 0.0}, {5.0, 3.2, 1.5}});
    solids.push_back({{-6.5, -4.0, 0.0}, {-5.0, -1.0, 0.9}});
    solids.push_back({{12.0, -8.0, 0.0}, {16.0, -7.0, 2.5}});
    solids.push_back({{-18.0, 6.0, 0.0}, {-15.5, 9.0, 1.2}});
    solids.push_back({{24.0, 12.0, 0.0}, {25.0, 18.0, 3.0}});
  }
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t = slab(inside, o, d).second;
    for (const Box3& b : solids) {
      const auto [enter, exit] = slab(b, o, d);
      if (enter <= exit && enter > 0.0) t = std::min(t, enter);
    }
    return t;
  }
  // 32 rings over +-25 degrees, one beam per azimuth step; points in the sensor frame, 40 m range.
  std::vector<Eigen::Vector3d> scan(const Rigid3d& T_world_sensor, double azimuth_step_deg) const {
    constexpr double kDeg = std::numbers::pi / 180.0;
    std::vector<Eigen::Vector3d> points;
    for (int ring = 0; ring < 32; ++ring) {
      const double elevation = (-25.0 + 50.0 * ring / 31.0) * kDeg;
      for (double az = 0.0; az < 360.0; az += azimuth_step_deg) {
        const Eigen::Vector3d d(std::cos(elevation) * std::cos(az * kDeg), std::cos(elevation) * std::sin(az * kDeg),
                                std::sin(elevation));
        const double t = cast(T_world_sensor.translation(), T_world_sensor.rotation() * d);
        if (t > 0.5 && t < 40.0) points.push_back(d * t);
      }
    }
    return points;
  }
};

struct Scene3d {
  MultiResolutionTsdf3d map{{0.1, 2, 3.0, 3.0}};
  std::vector<Eigen::Vector3d> points_in_sensor;  // thinned, as a loop-closure search would use
  Rigid3d truth = Rigid3d::from_translation_rpy({1.7, -2.2, 1.1}, 0.01, -0.015, 0.4);
  Rigid3d guess;
  double map_build_ms = 0.0;

  Scene3d() {
    const Hall3d hall;
    const TsdfRangeInserter3d inserter({});
    const auto start = std::chrono::steady_clock::now();
    // A lawnmower drive: 7 x 5 stops about 10 m apart.
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 5; ++j) {
        const Rigid3d T = Rigid3d::from_translation_rpy({-33.0 + 11.0 * i + 0.7 * j, -24.0 + 12.0 * j, 1.0}, 0.0, 0.0,
                                                        0.5 * (i + j));
        const std::vector<Eigen::Vector3d> local = hall.scan(T, 0.4);
        std::vector<Eigen::Vector3d> world;
        world.reserve(local.size());
        for (const Eigen::Vector3d& p : local) world.push_back(T * p);
        const Eigen::Vector3d origin = T.translation();
        map.insert(inserter, world, {&origin, 1}, {});
      }
    }
    map_build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::vector<Eigen::Vector3d> all = hall.scan(truth, 0.5);
    for (std::size_t i = 0; i < all.size(); i += 7) points_in_sensor.push_back(all[i]);
    guess = Rigid3d(truth.translation() + Eigen::Vector3d(1.23, -0.77, 0.14),
                    Eigen::Quaterniond(Eigen::AngleAxisd(6.3 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())) *
                        truth.rotation());
  }
};

const Scene3d& scene3d() {
  static const Scene3d s;
  return s;
}

// The default 0.05 m threshold is below what true matches score on a projective TSDF at 0.1 m voxels:
// nearest-voxel lookups and the distances along grazing rays to the far floor put the true pose of
// this scan at about 0.16 m, so the bench accepts at 0.2 m.
BranchAndBoundMatcher3dOptions window3d(bool small, bool refine, bool prune_with_threshold, int map_level = 0) {
  BranchAndBoundMatcher3dOptions o;
  o.map_level = map_level;
  if (small) {
    o.linear_search_window_xy_m = 1.5;
    o.linear_search_window_z_m = 0.3;
    o.angular_search_window_deg = 8.0;
  }
  o.max_mean_abs_tsdf_m = map_level == 0 ? 0.2 : 0.6;  // the coarse level's voxels are three times larger
  o.refine = refine;
  o.refinement.huber_scale_m = 0.1;
  o.prune_with_acceptance_threshold = prune_with_threshold;
  return o;
}

void report3d(benchmark::State& state, const BranchAndBoundMatch3d& m) {
  const Rigid3d& truth = scene3d().truth;
  state.counters["nodes_visited"] = static_cast<double>(m.nodes_visited);
  state.counters["leaves"] = static_cast<double>(m.leaves_evaluated);
  state.counters["score_m"] = m.score;
  state.counters["accepted"] = m.accepted ? 1.0 : 0.0;
  state.counters["refined"] = m.refined ? 1.0 : 0.0;
  state.counters["error_m"] = (m.T_submap_sensor.translation() - truth.translation()).norm();
  state.counters["error_deg"] =
      Eigen::AngleAxisd(m.T_submap_sensor.rotation().inverse() * truth.rotation()).angle() * 180.0 / std::numbers::pi;
  state.counters["step_deg"] = m.angular_step_rad * 180.0 / std::numbers::pi;
  state.counters["points"] = static_cast<double>(scene3d().points_in_sensor.size());
}

void BM_BranchAndBound3d(benchmark::State& state) {
  const BranchAndBoundMatcher3d matcher(scene3d().map, window3d(state.range(0) != 0, state.range(1) != 0,
                                                                state.range(2) != 0, static_cast<int>(state.range(3))));
  BranchAndBoundMatch3d last;
  for (auto _ : state) {
    auto m = matcher.match(scene3d().points_in_sensor, scene3d().guess);
    benchmark::DoNotOptimize(m);
    last = m.value();
  }
  report3d(state, last);
}
// (small window, refine, prune with the acceptance threshold, map level); the small window is the
// exhaustive one. Level 1 searches the 0.3 m grid and refines on the whole map.
BENCHMARK(BM_BranchAndBound3d)
    ->Args({1, 0, 1, 0})
    ->Args({1, 0, 0, 0})
    ->Args({0, 0, 1, 0})
    ->Args({0, 1, 1, 0})
    ->Args({0, 1, 1, 1})
    ->Unit(benchmark::kMillisecond);

void BM_Exhaustive3d(benchmark::State& state) {
  const BranchAndBoundMatcher3d matcher(scene3d().map, window3d(true, false, false));
  BranchAndBoundMatch3d last;
  for (auto _ : state) {
    auto m = matcher.match_exhaustive(scene3d().points_in_sensor, scene3d().guess);
    benchmark::DoNotOptimize(m);
    last = m.value();
  }
  report3d(state, last);
}
BENCHMARK(BM_Exhaustive3d)->Iterations(1)->Unit(benchmark::kMillisecond);

// Pyramid of level 0 (0.1 m) or 1 (0.3 m) at the default depth of 5 heights.
void BM_PyramidPrecomputation3d(benchmark::State& state) {
  BranchAndBoundMatcher3dOptions options = window3d(false, false, true);
  options.map_level = static_cast<int>(state.range(0));
  std::size_t bytes = 0;
  std::size_t blocks = 0;
  std::size_t top_blocks = 0;
  for (auto _ : state) {
    const BranchAndBoundMatcher3d matcher(scene3d().map, options);
    benchmark::DoNotOptimize(&matcher);
    bytes = matcher.memory_bytes();
    blocks = 0;
    for (int h = 0; h < matcher.pyramid().num_heights(); ++h) blocks += matcher.pyramid().block_count(h);
    top_blocks = matcher.pyramid().block_count(matcher.pyramid().num_heights() - 1);
  }
  const auto& grid = scene3d().map.level(options.map_level);
  state.counters["pyramid_MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["pyramid_blocks"] = static_cast<double>(blocks);
  state.counters["top_height_blocks"] = static_cast<double>(top_blocks);
  state.counters["grid_MB"] = static_cast<double>(grid.memory_bytes()) / 1e6;
  state.counters["grid_blocks"] = static_cast<double>(grid.block_count());
  state.counters["map_build_ms"] = scene3d().map_build_ms;
}
BENCHMARK(BM_PyramidPrecomputation3d)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
