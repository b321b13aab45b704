// Map-wide ("global") relocalisation of GlobalSlam3d in localisation mode: a pass started with no
// prior (or a wrong one) is placed by matching against every loaded submap, a pass through another
// hall is never placed, a kidnapped start is not adopted before two global searches agree, and
// lockstep runs are reproducible.

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/slam3d/active_submaps_3d.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "hall_global_slam_options.h"
#include "synthetic_scene_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double position_error(const Rigid3d& a, const Rigid3d& b) { return (a.translation() - b.translation()).norm(); }
double rotation_error_deg(const Rigid3d& a, const Rigid3d& b) { return a.rotation().angularDistance(b.rotation()) / kDeg; }

// A hall that looks the same after a half turn about its centre (every box has a twin at (-x, -y)),
// driven on the same ellipse (which is symmetric too): every view fits two placements equally well.
testing::Hall3d symmetric_hall() {
  testing::Hall3d h;
  const std::vector<testing::Box> half{
      {{2.0, 1.0, 0.0}, {3.0, 2.5, 2.0}},
      {{9.0, -7.0, 0.0}, {10.0, -6.0, 4.0}},
      {{-6.0, 6.5, 0.0}, {-3.5, 8.0, 1.0}},
  };
  h.obstacles.clear();
  for (const testing::Box& b : half) {
    h.obstacles.push_back(b);
    h.obstacles.push_back({{-b.max.x(), -b.max.y(), b.min.z()}, {-b.min.x(), -b.min.y(), b.max.z()}});
  }
  return h;
}

// The map of a drift-free loop through the hall (lockstep mapping, exported after finish()), or of its
// first `sweeps` poses.
GlobalSlam3dState map_of(const testing::Hall3d& hall, std::size_t sweeps = 0) {
  std::vector<Rigid3d> truth = testing::elliptic_drive(0.5, 1.08);
  if (sweeps > 0) truth.resize(std::min(sweeps, truth.size()));
  ActiveSubmaps3d active(testing::hall_submap_options());
  GlobalSlam3d slam(testing::hall_global_slam_options(true));
  std::vector<Eigen::Vector3d> ends;
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const testing::Hall3d::Scan scan = hall.scan(truth[i], 2.0, 25.0);
    ends.clear();
    normals.clear();
    for (const Eigen::Vector3f& q : scan.points) ends.push_back(truth[i] * Eigen::Vector3d(q.cast<double>()));
    for (const Eigen::Vector3d& n : scan.normals) normals.push_back(truth[i].rotation() * n);
    const Eigen::Vector3d origin = truth[i].translation();
    const auto inserted_into = active.insert(ends, {&origin, 1}, normals, truth[i]).inserted_into;
    slam.add_sweep(Time::from_seconds(0.1 * static_cast<double>(i)), truth[i], scan.points, inserted_into);
  }
  slam.finish();
  return slam.export_state();
}

const GlobalSlam3dState& hall_map() {
  static const GlobalSlam3dState map = map_of(testing::Hall3d{});
  return map;
}

// A hall of other proportions and furniture: nothing in it looks like the mapped one.
testing::Hall3d other_hall() {
  testing::Hall3d h;
  h.interior = {{-11.0, -7.5, 0.0}, {11.0, 7.5, 3.2}};
  h.obstacles = {
      {{-0.5, 1.0, 0.0}, {0.5, 2.0, 3.2}},
      {{-7.0, -3.0, 0.0}, {-5.0, -1.5, 1.0}},
      {{6.0, 2.0, 0.0}, {6.6, 2.6, 3.2}},
      {{3.0, -6.5, 0.0}, {5.5, -5.5, 1.8}},
  };
  return h;
}

// A localisation pass: the true poses, and the odometry (T_local_base) in a local frame placed at
// T_world_local_truth in the map, integrated from the true steps except at `kidnap` (if non-zero),
// where the robot is carried to truth[kidnap] while the odometry believes it made a normal 0.5 m step.
struct Pass {
  std::vector<Rigid3d> truth;
  std::vector<Rigid3d> odometry;
};

Pass make_pass(std::vector<Rigid3d> truth, const Rigid3d& T_world_local_truth, std::size_t kidnap = 0) {
  Pass p;
  p.truth = std::move(truth);
  p.odometry.push_back(T_world_local_truth.inverse() * p.truth.front());
  for (std::size_t i = 1; i < p.truth.size(); ++i) {
    const Rigid3d step = i == kidnap ? Rigid3d::from_translation_rpy({0.5, 0.0, 0.0}, 0.0, 0.0, 0.0)
                                     : p.truth[i - 1].inverse() * p.truth[i];
    p.odometry.push_back(p.odometry.back() * step);
  }
  return p;
}

// Part of the mapped ellipse, starting `start` steps in.
std::vector<Rigid3d> ellipse_part(std::size_t start, std::size_t count) {
  const std::vector<Rigid3d> all = testing::elliptic_drive(0.5, 2.0);  // parts may run past one loop
  if (start + count > all.size()) throw std::out_of_range("ellipse_part: past the drive");
  return {all.begin() + static_cast<std::ptrdiff_t>(start), all.begin() + static_cast<std::ptrdiff_t>(start + count)};
}

GlobalSlam3dOptions global_options(bool lockstep) {
  GlobalSlam3dOptions o = testing::hall_global_slam_options(lockstep);
  o.mode = GlobalSlam3dMode::kLocalization;
  o.unknown_initial_pose = true;
  o.global_angular_step_deg = 1.0;  // 360 deg per submap: a coarser step than the automatic 0.5 deg
  o.global_search_margin_xy_m = 2.0;
  o.global_max_mean_abs_tsdf_m = 0.18;  // local: 0.22
  o.global_min_overlap_fraction = 0.6;  // local: 0.5
  return o;
}

std::vector<Rigid3d> localize(GlobalSlam3d& slam, const testing::Hall3d& hall, const Pass& pass) {
  for (std::size_t i = 0; i < pass.truth.size(); ++i) {
    const testing::Hall3d::Scan scan = hall.scan(pass.truth[i], 2.0, 25.0);
    slam.add_sweep(Time::from_seconds(100.0 + 0.1 * static_cast<double>(i)), pass.odometry[i], scan.points, {});
  }
  return slam.finish();
}

// 15 m and 120 deg away from the map frame: no windowed search could bridge that.
const Rigid3d kFarPlacement = Rigid3d::from_translation_rpy({15.0, -4.0, 0.0}, 0.0, 0.0, 120.0 * kDeg);

TEST(GlobalSlam3dRelocalization, PlacesAPassWithoutAPriorAnywhereInTheMap) {
  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), global_options(true));
  const Pass pass = make_pass(ellipse_part(20, 40), kFarPlacement);
  const std::vector<Rigid3d> poses = localize(*slam, testing::Hall3d{}, pass);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_EQ(s.global_fixes, 1u);
  EXPECT_GE(s.global_searches, 2u);  // confirmed by a second search
  EXPECT_EQ(s.global_ambiguous, 0u);
  ASSERT_EQ(poses.size(), pass.truth.size());
  double worst_m = 0.0;
  double worst_deg = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    worst_m = std::max(worst_m, position_error(poses[i], pass.truth[i]));
    worst_deg = std::max(worst_deg, rotation_error_deg(poses[i], pass.truth[i]));
  }
  EXPECT_LT(worst_m, 0.2);
  EXPECT_LT(worst_deg, 2.0);
  EXPECT_LT(position_error(slam->T_world_local(), kFarPlacement), 0.2);
  EXPECT_LT(rotation_error_deg(slam->T_world_local(), kFarPlacement), 2.0);
  // After the fix the windowed searches track the pass.
  EXPECT_GT(s.localization_matched_sweeps, 2u);
}

// A wrong prior and a lost tracker: after the rejected windowed searches the global search places it.
TEST(GlobalSlam3dRelocalization, FindsTheMapAfterRejectedWindowedSearchesFromAWrongPrior) {
  GlobalSlam3dOptions o = global_options(true);
  o.unknown_initial_pose = false;  // initial_T_world_local = identity: 15 m and 120 deg off
  o.relocalization_after_rejections = 3;
  o.global_search_after_rejections = 6;
  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), o);
  const Pass pass = make_pass(ellipse_part(20, 60), kFarPlacement);
  const std::vector<Rigid3d> poses = localize(*slam, testing::Hall3d{}, pass);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_GT(s.relocalizations, 0u);
  EXPECT_EQ(s.global_fixes, 1u);
  ASSERT_EQ(poses.size(), pass.truth.size());
  EXPECT_LT(position_error(poses.back(), pass.truth.back()), 0.2);
  EXPECT_LT(rotation_error_deg(poses.back(), pass.truth.back()), 2.0);

  o.global_search_after_rejections = 0;  // without it the pass is never found
  const std::unique_ptr<GlobalSlam3d> lost = GlobalSlam3d::from_state(hall_map(), o);
  const std::vector<Rigid3d> lost_poses = localize(*lost, testing::Hall3d{}, pass);
  EXPECT_EQ(lost->statistics().global_searches, 0u);
  EXPECT_GT(position_error(lost_poses.back(), pass.truth.back()), 5.0);
}

TEST(GlobalSlam3dRelocalization, NeverPlacesAPassThroughAPlaceThatIsNotInTheMap) {
  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), global_options(true));
  const Pass pass = make_pass(ellipse_part(0, 50), kFarPlacement);
  localize(*slam, other_hall(), pass);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_GE(s.global_searches, 3u);
  EXPECT_EQ(s.global_fixes, 0u);
  EXPECT_EQ(s.accepted, 0u);
  EXPECT_EQ(s.localization_matched_sweeps, 0u);
}

// Kidnapped between the first and the second global search: the first placement is not confirmed by
// the second, so the fix waits for a third that agrees with the second (the true one after the kidnap).
TEST(GlobalSlam3dRelocalization, AdoptsAPlacementOnlyWhenTwoConsecutiveSearchesAgree) {
  std::vector<Rigid3d> truth = ellipse_part(0, 5);
  const std::vector<Rigid3d> after = ellipse_part(40, 45);
  truth.insert(truth.end(), after.begin(), after.end());
  const Pass pass = make_pass(truth, kFarPlacement, 5);
  const Rigid3d T_world_local_after_kidnap = pass.truth[5] * pass.odometry[5].inverse();
  ASSERT_GT(position_error(T_world_local_after_kidnap, kFarPlacement), 3.0);

  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), global_options(true));
  const std::vector<Rigid3d> poses = localize(*slam, testing::Hall3d{}, pass);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_EQ(s.global_fixes, 1u);
  EXPECT_GE(s.global_searches, 3u);
  EXPECT_LT(position_error(poses.back(), pass.truth.back()), 0.2);
  EXPECT_LT(position_error(slam->T_world_local(), T_world_local_after_kidnap), 0.3);

  // Adopting the first placement unconfirmed puts the frame where the robot was before the kidnap.
  GlobalSlam3dOptions first_only = global_options(true);
  first_only.global_confirmations = 1;
  const std::unique_ptr<GlobalSlam3d> first = GlobalSlam3d::from_state(hall_map(), first_only);
  const std::vector<Rigid3d> first_poses = localize(*first, testing::Hall3d{}, pass);
  EXPECT_EQ(first->statistics().global_fixes, 1u);
  EXPECT_EQ(first->statistics().global_searches, 1u);  // adopted at once, the placement before the kidnap
  EXPECT_GT(position_error(first_poses.back(), pass.truth.back()), 1.0);
}

// In the symmetric hall the true placement and its half-turn twin score alike: the search must give
// up (ambiguous) rather than pick one; without the margin test it adopts one of the two.
TEST(GlobalSlam3dRelocalization, GivesUpWhereTwoDistinctPlacementsScoreAlike) {
  const testing::Hall3d hall = symmetric_hall();
  const GlobalSlam3dState map = map_of(hall);
  const Pass pass = make_pass(ellipse_part(10, 40), kFarPlacement);
  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(map, global_options(true));
  localize(*slam, hall, pass);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_GE(s.global_searches, 3u);
  EXPECT_GT(s.global_ambiguous, 0u);
  EXPECT_EQ(s.global_fixes, 0u);

  GlobalSlam3dOptions no_margin = global_options(true);
  no_margin.global_ambiguity_ratio = 0.0;
  no_margin.global_confirmations = 1;
  const std::unique_ptr<GlobalSlam3d> hasty = GlobalSlam3d::from_state(map, no_margin);
  localize(*hasty, hall, pass);
  EXPECT_EQ(hasty->statistics().global_fixes, 1u);
}

TEST(GlobalSlam3dRelocalization, LockstepGlobalSearchIsBitIdentical) {
  const Pass pass = make_pass(ellipse_part(30, 40), kFarPlacement);
  std::vector<std::vector<Rigid3d>> runs;
  std::vector<GlobalSlam3dStatistics> stats;
  for (int run = 0; run < 2; ++run) {
    const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), global_options(true));
    runs.push_back(localize(*slam, testing::Hall3d{}, pass));
    stats.push_back(slam->statistics());
  }
  EXPECT_EQ(stats[0].global_fixes, 1u);
  EXPECT_EQ(stats[0].global_searches, stats[1].global_searches);
  EXPECT_EQ(stats[0].searches, stats[1].searches);
  EXPECT_EQ(stats[0].accepted, stats[1].accepted);
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].translation(), runs[1][i].translation()) << i;
    EXPECT_EQ(runs[0][i].rotation().coeffs(), runs[1][i].rotation().coeffs()) << i;
  }
}

// Background mode: the search runs while sweeps keep arriving (paced like a slow producer) and its
// outcome is taken at a later add_sweep(); how many sweeps that takes depends on the machine (a
// sanitizer build searches many times slower, so its first outcomes come in after the pass). So once
// the pass ends the robot stands at its last pose and sweeps keep coming, up to a wall-clock limit,
// until the fix and 15 sweeps after it. The pass is the one PlacesAPassWithoutAPriorAnywhereInTheMap
// places in lockstep, so its last pose is one a single sweep can be placed from. Not every pose is:
// from some (140 sweeps into the drive, for one) the best leaf of every submap scores above this
// file's strict global threshold (0.18 m; correct revisits score up to 0.22 m in this hall), and a
// robot standing there is never placed in any mode. The old version of this test stood there, which
// is why it failed only in the sanitizer build, whose outcomes arrive after the pass.
TEST(GlobalSlam3dRelocalization, PlacesThePassWithBackgroundSearchesAndSolves) {
  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(hall_map(), global_options(false));
  const Pass pass = make_pass(ellipse_part(20, 40), kFarPlacement);
  const testing::Hall3d hall;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  std::size_t fed = 0;
  std::optional<std::size_t> fixed_at;
  std::size_t last = 0;  // index into the pass of the latest sweep
  for (; !fixed_at || fed < *fixed_at + 15; ++fed) {
    if (fed >= pass.truth.size() && std::chrono::steady_clock::now() > give_up) break;
    last = std::min(fed, pass.truth.size() - 1);
    const testing::Hall3d::Scan scan = hall.scan(pass.truth[last], 2.0, 25.0);
    const std::size_t index =
        slam->add_sweep(Time::from_seconds(0.1 * static_cast<double>(fed)), pass.odometry[last], scan.points, {});
    EXPECT_EQ(index, slam->statistics().sweeps - 1);
    if (!fixed_at && slam->statistics().global_fixes > 0) fixed_at = fed;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::vector<Rigid3d> poses = slam->finish();
  const GlobalSlam3dStatistics st = slam->statistics();
  ASSERT_TRUE(fixed_at) << "no fix within the pass and 240 s of standing still: " << fed << " sweeps, "
                        << st.global_searches << " global searches (" << st.global_ambiguous << " ambiguous, "
                        << st.global_search_cpu_s << " CPU-s), " << st.searches << " searches, " << st.accepted
                        << " accepted";
  EXPECT_EQ(slam->statistics().global_fixes, 1u);
  ASSERT_EQ(poses.size(), fed);
  EXPECT_LT(position_error(poses.back(), pass.truth[last]), 0.2);
  EXPECT_LT(rotation_error_deg(poses.back(), pass.truth[last]), 2.0);
}

// A map saved before any of its submaps finished (a short run: 8 sweeps, 10 per submap) holds only
// submaps that were active when it was saved. The state keeps their maps as of saving and localisation
// searches them, so a robot standing where that run went is placed; without those maps (format
// version 1 files, or levels that could not be copied) there is nothing to match against.
TEST(GlobalSlam3dRelocalization, PlacesARobotInAMapWhoseSubmapsWereAllUnfinishedWhenSaved) {
  const GlobalSlam3dState short_map = map_of(testing::Hall3d{}, 8);
  ASSERT_EQ(short_map.finished_submaps, 0u);
  std::size_t active_stored = 0;
  for (const GlobalSlam3dState::Submap& m : short_map.submaps) {
    active_stored += m.map_state == SubmapMapState3d::kActiveStored ? 1 : 0;
  }
  ASSERT_EQ(active_stored, short_map.submaps.size());
  const Rigid3d mapped_pose = testing::elliptic_drive(0.5, 1.08)[4];
  const Pass standing = make_pass(std::vector<Rigid3d>(30, mapped_pose), kFarPlacement);

  const std::unique_ptr<GlobalSlam3d> slam = GlobalSlam3d::from_state(short_map, global_options(true));
  const std::vector<Rigid3d> poses = localize(*slam, testing::Hall3d{}, standing);
  EXPECT_EQ(slam->statistics().global_fixes, 1u);
  EXPECT_LT(position_error(poses.back(), mapped_pose), 0.2);
  EXPECT_LT(rotation_error_deg(poses.back(), mapped_pose), 2.0);

  GlobalSlam3dState without = short_map;
  for (GlobalSlam3dState::Submap& m : without.submaps) {
    m.map_state = SubmapMapState3d::kActive;
    m.levels.clear();
  }
  const std::unique_ptr<GlobalSlam3d> blind = GlobalSlam3d::from_state(std::move(without), global_options(true));
  localize(*blind, testing::Hall3d{}, standing);
  EXPECT_EQ(blind->statistics().global_searches, 0u);  // no submap to search
  EXPECT_EQ(blind->statistics().global_fixes, 0u);
}

TEST(GlobalSlam3dRelocalization, RejectsInconsistentGlobalOptions) {
  GlobalSlam3dOptions o = global_options(true);
  o.global_confirmations = 0;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
  o = global_options(true);
  o.global_search_margin_xy_m = -1.0;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
  o = global_options(true);
  o.global_min_overlap_fraction = 1.5;
  EXPECT_THROW(GlobalSlam3d{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
