// Saving, loading and localisation on real data: maps the first 200 scans of the shared aces log
// (committed laser-2d parameters, lockstep), saves the state, and
//   1. continues mapping from the loaded state: bit for bit the run that was never saved;
//   2. localises the same 200 scans in the loaded (frozen) map from a first-pose guess 0.5 m and 5 deg
//      off: as accurate against the reference as the mapping, 90 % of the scans within 0.1 m / 2 deg
//      of their mapped pose, the map unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "cairn/drivers/carmen/carmen_log_reader.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/slam2d/slam_2d.h"
#include "cairn/mapping/slam2d/slam_2d_options.h"

namespace cairn {
namespace {

constexpr std::size_t kScans = 200;
constexpr std::size_t kSaveAt = 120;

std::string log_path() {
  return std::string(CAIRN_SHARED_DATA_DIR) + "/radish-corrected-carmen-2d/aces-corrected.log.gz";
}

mapping::Slam2dOptions committed_options() {
  return mapping::load_slam2d_options(std::string(CAIRN_SOURCE_DIR) + "/config/slam2d/laser-2d.yaml");
}

double ate_rmse(const mapping::Trajectory2d& estimate, const mapping::Trajectory2d& reference) {
  mapping::AbsoluteTrajectoryErrorOptions ate;
  ate.association.mode = mapping::TrajectoryAssociation::kByIndex;
  const auto a = mapping::absolute_trajectory_error(mapping::to_trajectory_3d(estimate),
                                                    mapping::to_trajectory_3d(reference), ate);
  EXPECT_TRUE(a.ok());
  return a.ok() ? a->translation_m.rmse : 1e9;
}

Rigid2d odometry_at(const drivers::CarmenLog& log, std::size_t scan) {
  const std::size_t before = log.odometry_before_scan[scan];
  return before == 0 ? Rigid2d::identity() : log.odometry[before - 1].pose;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / ("cairn_map_2d_state_" + name);
}

TEST(Map2dRadishState, AcesSaveLoadContinuesBitExactAndLocalisesInTheFrozenMap) {
  const std::string path = log_path();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << path;
  const auto log = drivers::read_carmen_log(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_GE(log->scans.size(), kScans);
  const mapping::Slam2dOptions options = committed_options();
  ASSERT_TRUE(options.loop_closure.deterministic);

  mapping::Slam2d reference(options);
  mapping::Slam2d original(options);
  for (std::size_t i = 0; i < kSaveAt; ++i) {
    reference.add_scan(log->scans[i].scan, odometry_at(*log, i));
    original.add_scan(log->scans[i].scan, odometry_at(*log, i));
  }
  const std::filesystem::path half = temp_file("half.cslam2d");
  ASSERT_TRUE(original.save(half).ok());
  auto restored = mapping::Slam2d::load(half, options);
  ASSERT_TRUE(restored.ok()) << restored.error().message;
  for (std::size_t i = kSaveAt; i < kScans; ++i) {
    reference.add_scan(log->scans[i].scan, odometry_at(*log, i));
    (*restored)->add_scan(log->scans[i].scan, odometry_at(*log, i));
  }
  reference.finish();
  (*restored)->finish();
  const std::vector<Rigid2d> mapped = reference.trajectory();
  const std::vector<Rigid2d> continued = (*restored)->trajectory();
  ASSERT_EQ(continued.size(), mapped.size());
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    EXPECT_EQ(continued[i].translation(), mapped[i].translation()) << i;
    EXPECT_EQ(continued[i].angle_rad(), mapped[i].angle_rad()) << i;
  }
  EXPECT_GT(reference.statistics().finished_submaps, 5U);

  const std::filesystem::path full = temp_file("full.cslam2d");
  ASSERT_TRUE(reference.save(full).ok());
  std::printf("state file of %zu scans, %zu submaps: %.1f MB\n", kScans, reference.statistics().submaps,
              static_cast<double>(std::filesystem::file_size(full)) / 1e6);
  mapping::Slam2dOptions localization = options;
  localization.mode = mapping::Slam2dMode::kLocalization;

  auto localizer = mapping::Slam2d::load(full, localization);
  ASSERT_TRUE(localizer.ok()) << localizer.error().message;
  const Rigid2d offset({0.5, 0.0}, 5.0 * std::numbers::pi / 180.0);
  (*localizer)->set_initial_pose(mapped.front() * offset);
  for (std::size_t i = 0; i < kScans; ++i) (*localizer)->add_scan(log->scans[i].scan, odometry_at(*log, i));
  const std::vector<Rigid2d> localized = (*localizer)->trajectory();
  ASSERT_EQ(localized.size(), kScans);
  // Against the reference (FLASER poses, SE(2)-aligned): localising in the map is about as good as
  // the mapping itself; and most scans land where the mapping put them (the mapping's own outliers,
  // e.g. a scan node whose local match failed, are where the two differ).
  mapping::Trajectory2d mapped_trajectory;
  mapping::Trajectory2d localized_trajectory;
  mapping::Trajectory2d reference_trajectory;
  std::size_t close = 0;
  for (std::size_t i = 0; i < kScans; ++i) {
    const Time stamp = log->scans[i].scan.stamp;
    mapped_trajectory.push_back({stamp, mapped[i]});
    localized_trajectory.push_back({stamp, localized[i]});
    reference_trajectory.push_back({stamp, log->scans[i].laser_pose});
    const Rigid2d d = mapped[i].inverse() * localized[i];
    if (i >= 3 && d.translation().norm() < 0.1 && std::fabs(d.angle_rad()) < 2.0 * std::numbers::pi / 180.0) ++close;
  }
  const double mapped_ate_m = ate_rmse(mapped_trajectory, reference_trajectory);
  const double localized_ate_m = ate_rmse(localized_trajectory, reference_trajectory);
  const mapping::Slam2dStatistics s = (*localizer)->statistics();
  std::printf("localised %zu/%zu scans (%zu relocalisations); ATE vs reference: localised %.3f m, mapped %.3f m; "
              "%zu/%zu within 0.1 m / 2 deg of the mapped pose\n",
              s.matched_scans, s.scans, s.relocalizations, localized_ate_m, mapped_ate_m, close, kScans - 3);
  EXPECT_LT(localized_ate_m, mapped_ate_m + 0.05);
  EXPECT_GE(close, (kScans - 3) * 9 / 10);
  EXPECT_GE(s.matched_scans, kScans * 9 / 10);
  EXPECT_LT((localized.front().translation() - mapped.front().translation()).norm(), 0.1);  // off the wrong guess
  EXPECT_EQ(s.submaps, reference.statistics().submaps);  // frozen
  const mapping::Slam2dState after = (*localizer)->export_state();
  const mapping::Slam2dState mapped_state = reference.export_state();
  EXPECT_EQ(after.submaps.size(), mapped_state.submaps.size());
  EXPECT_EQ(after.graph_nodes.size(), mapped_state.graph_nodes.size());
  EXPECT_EQ(after.constraints.size(), mapped_state.constraints.size());
  std::filesystem::remove(half);
  std::filesystem::remove(full);
}

}  // namespace
}  // namespace cairn
