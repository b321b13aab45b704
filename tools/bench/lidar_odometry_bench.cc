// Cost of the 3D mapping core on a synthetic room (32 beams x 1 deg = ~11.5k points per turn, 5 Hz):
// TSDF insertion per sweep (projective, two levels, 2 m carving) and one lidar-inertial odometry
// step (registration + insertion), continuous-time vs discrete. The real-time factor of a step is
// the sweep duration (0.2 s) over its time.
#include <cmath>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "cairn/estimation/lidar_inertial_odometry.h"
#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "../../tests/support/box_room.h"

namespace {

using cairn::Duration;
using cairn::Rigid3d;
using cairn::Time;

constexpr std::int64_t kSweepNs = 200'000'000;
constexpr double kDeg = std::numbers::pi / 180.0;

Rigid3d pose_at(Time t) {
  const double s = t.to_seconds();
  return Rigid3d::from_translation_rpy({-1.0 + 0.4 * s, 0.2 * std::sin(s), 1.0}, 0.0,
                                       8.0 * kDeg * std::sin(2.0 * std::numbers::pi * s), 0.3 * s);
}

using Sweep = cairn::testing::MovingSweep;

Sweep make_sweep(Time start) { return cairn::testing::scan_while_moving(cairn::testing::BoxRoom{}, start, kSweepNs, pose_at); }

void BM_TsdfInsertSweep(benchmark::State& state) {
  const Sweep sweep = make_sweep(Time::from_ns(0));
  std::vector<Eigen::Vector3d> ends;
  for (const Eigen::Vector3f& p : sweep.points) ends.push_back(pose_at(Time::from_ns(0)) * Eigen::Vector3d(p.cast<double>()));
  const Eigen::Vector3d origin = pose_at(Time::from_ns(0)).translation();
  cairn::mapping::TsdfRangeInserter3dOptions inserter_options;
  inserter_options.update_rule = state.range(0) == 0 ? cairn::mapping::TsdfUpdateRule::kProjective
                                                     : cairn::mapping::TsdfUpdateRule::kApproximateEuclidean;
  const cairn::mapping::TsdfRangeInserter3d inserter(inserter_options);
  cairn::mapping::MultiResolutionTsdf3d map({0.1, 2, 3.0, 3.0});
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.insert(inserter, ends, {&origin, 1}, {}));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * ends.size()));
  state.counters["points"] = static_cast<double>(ends.size());
}
BENCHMARK(BM_TsdfInsertSweep)->Arg(0)->ArgNames({"euclidean"})->Unit(benchmark::kMillisecond);

void BM_LidarOdometryStep(benchmark::State& state) {
  cairn::estimation::LidarInertialOdometryOptions options;
  options.continuous_time = state.range(0) != 0;
  options.submaps.map = {0.1, 2, 3.0, 3.0};
  options.submaps.insertions_per_submap = 1000;  // one submap: steady-state registration cost
  std::vector<Sweep> sweeps;
  for (int k = 0; k < 8; ++k) sweeps.push_back(make_sweep(Time::from_ns(k * kSweepNs)));
  for (auto _ : state) {
    state.PauseTiming();
    cairn::estimation::LidarInertialOdometry odometry(options, [](Time t) { return std::optional<Rigid3d>(pose_at(t)); });
    state.ResumeTiming();
    for (int k = 0; k < 8; ++k) {
      cairn::estimation::LidarSweepInput input;
      input.start_time = Time::from_ns(k * kSweepNs);
      input.end_time = Time::from_ns((k + 1) * kSweepNs - 1);
      input.points_in_base = sweeps[static_cast<std::size_t>(k)].points;
      input.time_offsets_ns = sweeps[static_cast<std::size_t>(k)].offsets_ns;
      benchmark::DoNotOptimize(odometry.add_sweep(input));
    }
  }
  // Per sweep; real-time factor = 0.2 s / time per sweep.
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 8));
}
BENCHMARK(BM_LidarOdometryStep)->Arg(1)->Arg(0)->ArgNames({"continuous"})->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
