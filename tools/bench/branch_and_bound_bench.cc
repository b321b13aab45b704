// Branch-and-bound vs exhaustive TSDF constraint search (thesis 5.6.2) on a synthetic room: the same
// window (+-3 m, +-30 degrees, 0.05 m cells, rotation step derived from the scan's range), the
// same scan. Counters: nodes whose bound or score was evaluated, leaves scored, final score.
//
// The scene is analytic: walls are segments, the grid holds the signed distance to the nearest wall
// within the truncation band, and the scan samples the walls within range of the sensor (no
// occlusion).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"
#include "cairn/mapping/constraint_search/branch_and_bound_matcher_2d.h"
#include "cairn/mapping/tsdf2d/tsdf_grid_2d.h"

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

}  // namespace

BENCHMARK_MAIN();
