#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "cairn/mapping/slam3d/active_submaps_3d.h"
#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "cairn/mapping/slam3d/global_slam_3d_state_file.h"
#include "hall_global_slam_options.h"
#include "synthetic_scene_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The options of global_slam_3d_test.cc (same scene, same drive), lockstep.
Submap3dOptions submap_options() { return testing::hall_submap_options(); }
GlobalSlam3dOptions test_options() { return testing::hall_global_slam_options(true); }

// A drive through the hall and the producer of its sweeps: like the odometry, it builds the submaps as
// the sweeps come (GlobalSlam3d reads a submap once it has finished, so sweeps must be handed over as
// they are made), and feeds every sweep to each back-end given.
class Drive {
 public:
  Drive(double step_m, double loops, double scale, double yaw_bias_rad, bool build_submaps)
      : truth_(testing::elliptic_drive(step_m, loops)),
        odometry_(testing::drifting_odometry(truth_, scale, yaw_bias_rad)),
        build_submaps_(build_submaps),
        active_(submap_options()) {}

  const std::vector<Rigid3d>& truth() const { return truth_; }
  const std::vector<Rigid3d>& odometry() const { return odometry_; }
  std::size_t size() const { return truth_.size(); }

  // Sweeps [next, end) to every back-end.
  void feed(const std::vector<GlobalSlam3d*>& slams, std::size_t end) {
    for (; next_ < end; ++next_) {
      const std::size_t i = next_;
      const testing::Hall3d::Scan scan = hall_.scan(truth_[i], 2.0, 25.0);
      std::vector<std::shared_ptr<const Submap3d>> inserted_into;
      if (build_submaps_) {
        ends_.clear();
        normals_.clear();
        for (const Eigen::Vector3f& q : scan.points) ends_.push_back(odometry_[i] * Eigen::Vector3d(q.cast<double>()));
        for (const Eigen::Vector3d& n : scan.normals) normals_.push_back(odometry_[i].rotation() * n);
        const Eigen::Vector3d origin = odometry_[i].translation();
        inserted_into = active_.insert(ends_, {&origin, 1}, normals_, odometry_[i]).inserted_into;
      }
      for (GlobalSlam3d* slam : slams) {
        slam->add_sweep(Time::from_seconds(0.1 * static_cast<double>(i)), odometry_[i], scan.points, inserted_into);
      }
    }
  }

 private:
  testing::Hall3d hall_;
  std::vector<Rigid3d> truth_;
  std::vector<Rigid3d> odometry_;  // T_local_base
  bool build_submaps_;
  ActiveSubmaps3d active_;
  std::size_t next_ = 0;
  std::vector<Eigen::Vector3d> ends_;
  std::vector<Eigen::Vector3d> normals_;
};

// The drifting drive of global_slam_3d_test.cc: a bit more than one loop, 2.5 % scale error and
// 0.15 deg of yaw bias per 0.5 m step.
Drive drifting_drive(bool build_submaps) { return Drive(0.5, 1.08, 1.025, 0.15 * kDeg, build_submaps); }

double position_error(const Rigid3d& a, const Rigid3d& b) { return (a.translation() - b.translation()).norm(); }
double rotation_error_deg(const Rigid3d& a, const Rigid3d& b) { return a.rotation().angularDistance(b.rotation()) / kDeg; }

// Per process: ctest runs every case of this file as its own process, in parallel.
std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("cairn_global_slam_3d_state_test_" + std::to_string(::getpid()) + "_" + name);
}

void expect_same_pose(const Rigid3d& a, const Rigid3d& b, double tolerance, const std::string& what) {
  EXPECT_LT(position_error(a, b), tolerance) << what;
  EXPECT_LT(a.rotation().angularDistance(b.rotation()), tolerance) << what;
}

void expect_equal_states(const GlobalSlam3dState& a, const GlobalSlam3dState& b) {
  EXPECT_EQ(a.map_level, b.map_level);
  EXPECT_EQ(a.levels, b.levels);
  ASSERT_EQ(a.sweeps.size(), b.sweeps.size());
  for (std::size_t i = 0; i < a.sweeps.size(); ++i) {
    EXPECT_EQ(a.sweeps[i].time, b.sweeps[i].time);
    expect_same_pose(a.sweeps[i].T_local_base, b.sweeps[i].T_local_base, 1e-12, "sweep " + std::to_string(i));
    EXPECT_EQ(a.sweeps[i].graph_node, b.sweeps[i].graph_node);
    EXPECT_EQ(a.sweeps[i].submaps, b.sweeps[i].submaps);
    EXPECT_EQ(a.sweeps[i].matching_points, b.sweeps[i].matching_points);
  }
  ASSERT_EQ(a.submaps.size(), b.submaps.size());
  for (std::size_t i = 0; i < a.submaps.size(); ++i) {
    expect_same_pose(a.submaps[i].T_local_submap, b.submaps[i].T_local_submap, 1e-12, "submap " + std::to_string(i));
    EXPECT_EQ(a.submaps[i].graph_node, b.submaps[i].graph_node);
    EXPECT_EQ(a.submaps[i].sweeps, b.submaps[i].sweeps);
    EXPECT_EQ(a.submaps[i].map_state, b.submaps[i].map_state);
    EXPECT_TRUE(a.submaps[i].levels == b.submaps[i].levels) << "submap " << i;
  }
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].kind, b.nodes[i].kind);
    EXPECT_EQ(a.nodes[i].fixed, b.nodes[i].fixed);
    expect_same_pose(a.nodes[i].pose, b.nodes[i].pose, 1e-12, "node " + std::to_string(i));
  }
  ASSERT_EQ(a.constraints.size(), b.constraints.size());
  for (std::size_t i = 0; i < a.constraints.size(); ++i) {
    EXPECT_EQ(a.constraints[i].from_node, b.constraints[i].from_node);
    EXPECT_EQ(a.constraints[i].to_node, b.constraints[i].to_node);
    EXPECT_EQ(a.constraints[i].kind, b.constraints[i].kind);
    EXPECT_EQ(a.constraints[i].information, b.constraints[i].information);
    expect_same_pose(a.constraints[i].T_from_to, b.constraints[i].T_from_to, 1e-12, "constraint " + std::to_string(i));
  }
  EXPECT_EQ(a.searched, b.searched);
  expect_same_pose(a.T_world_local, b.T_world_local, 1e-12, "T_world_local");
  EXPECT_EQ(a.loop_closures, b.loop_closures);
  EXPECT_EQ(a.finished_submaps, b.finished_submaps);
  EXPECT_EQ(a.searches, b.searches);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.optimizations, b.optimizations);
}

// Saved after finish() half-way through the drive (before the loop closes), loaded and continued: the
// same poses as a run that only called finish() there; the state survives export, save, load, export.
TEST(GlobalSlam3dState, RoundTripsAndALoadedRunContinuesLikeAnUninterruptedOne) {
  Drive drive = drifting_drive(true);
  const std::size_t split = drive.size() / 2;
  GlobalSlam3d uninterrupted(test_options());
  GlobalSlam3d first_half(test_options());
  drive.feed({&uninterrupted, &first_half}, split);
  uninterrupted.finish();
  first_half.finish();

  const GlobalSlam3dState exported = first_half.export_state();
  EXPECT_GT(exported.finished_submaps, 0u);
  std::size_t stored = 0;
  std::size_t active = 0;
  for (const GlobalSlam3dState::Submap& m : exported.submaps) {
    stored += m.map_state == SubmapMapState3d::kStored ? 1 : 0;
    active += m.map_state == SubmapMapState3d::kActiveStored ? 1 : 0;
  }
  EXPECT_EQ(stored, exported.finished_submaps);
  EXPECT_GT(active, 0u);  // the producer's unfinished submaps with their maps, continued after loading
  const std::filesystem::path file = temp_file("round_trip.state");
  ASSERT_TRUE(first_half.save(file));
  Result<std::unique_ptr<GlobalSlam3d>> loaded = GlobalSlam3d::load(file, test_options());
  ASSERT_TRUE(loaded) << loaded.error().message;
  expect_equal_states(exported, (*loaded)->export_state());
  EXPECT_EQ((*loaded)->statistics().loaded_sweeps, split);
  EXPECT_EQ((*loaded)->trajectory().size(), split);

  drive.feed({&uninterrupted, loaded->get()}, drive.size());
  const std::vector<Rigid3d> expected = uninterrupted.finish();
  const std::vector<Rigid3d> continued = (*loaded)->finish();
  ASSERT_EQ(continued.size(), drive.size());
  ASSERT_EQ(expected.size(), continued.size());
  for (std::size_t i = 0; i < expected.size(); ++i) expect_same_pose(expected[i], continued[i], 1e-6, "sweep " + std::to_string(i));
  const GlobalSlam3dStatistics a = uninterrupted.statistics();
  const GlobalSlam3dStatistics b = (*loaded)->statistics();
  EXPECT_GT(b.accepted, exported.loop_closures);  // the loop closed after loading
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.searches, b.searches);
  EXPECT_EQ(a.submaps, b.submaps);  // the saved active submaps were recognised, not added again
  EXPECT_EQ(a.finished_submaps, b.finished_submaps);
  EXPECT_LT(position_error(continued.back(), drive.truth().back()), 0.3);
  std::filesystem::remove(file);
}

GlobalSlam3dState small_state() {
  GlobalSlam3dState s;
  s.map_level = 0;
  s.levels = {{0.2, 0.6}};
  s.nodes = {{PoseGraphNodeKind3d::kScan, Rigid3d(), true}, {PoseGraphNodeKind3d::kSubmap, Rigid3d(), false}};
  GlobalSlam3dState::Sweep sweep;
  sweep.time = Time::from_seconds(1.0);
  sweep.graph_node = 0;
  sweep.submaps = {0};
  sweep.matching_points = {Eigen::Vector3f(1.0F, 2.0F, 3.0F)};
  s.sweeps = {sweep};
  GlobalSlam3dState::Submap submap;
  submap.graph_node = 1;
  submap.sweeps = {0};
  submap.map_state = SubmapMapState3d::kStored;
  TsdfBlockState3d block;
  block.index = {1, -2, 3};
  block.voxels[5] = {0.1F, 2.0F};
  submap.levels = {{block}};
  s.submaps = {submap};
  PoseGraphConstraint3d c;
  c.from_node = 1;
  c.to_node = 0;
  c.kind = PoseGraphConstraintKind3d::kLocalMatch;
  s.constraints = {c};
  s.searched = {{0, 0}};
  return s;
}

std::vector<char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::filesystem::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string load_error(const std::filesystem::path& path) {
  const Result<GlobalSlam3dState> r = load_global_slam_3d_state(path);
  return r ? std::string("loaded") : r.error().message;
}

TEST(GlobalSlam3dState, DamagedFilesGiveErrorsNamingTheFileFieldAndOffset) {
  const std::filesystem::path file = temp_file("damaged.state");
  ASSERT_TRUE(save_global_slam_3d_state(file, small_state()));
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".tmp"));
  const Result<GlobalSlam3dState> good = load_global_slam_3d_state(file);
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_TRUE(good->submaps[0].levels == small_state().submaps[0].levels);
  EXPECT_EQ(good->sweeps[0].matching_points, small_state().sweeps[0].matching_points);
  const std::vector<char> bytes = read_bytes(file);

  std::vector<char> damaged = bytes;
  damaged[0] = 'X';
  write_bytes(file, damaged);
  EXPECT_NE(load_error(file).find("bad magic at offset 0"), std::string::npos) << load_error(file);
  EXPECT_NE(load_error(file).find(file.string()), std::string::npos);

  damaged = bytes;
  damaged[8] = 1;  // version 1: the same layout without map state 3 (the payload's CRC does not cover the header)
  write_bytes(file, damaged);
  const Result<GlobalSlam3dState> version_1 = load_global_slam_3d_state(file);
  ASSERT_TRUE(version_1) << version_1.error().message;
  EXPECT_TRUE(version_1->submaps[0].levels == small_state().submaps[0].levels);

  damaged = bytes;
  damaged[8] = 7;
  write_bytes(file, damaged);
  EXPECT_NE(load_error(file).find("format version 7 at offset 8"), std::string::npos) << load_error(file);

  write_bytes(file, std::vector<char>(bytes.begin(), bytes.begin() + 10));
  EXPECT_NE(load_error(file).find("truncated at offset 8 (field format_version)"), std::string::npos) << load_error(file);

  write_bytes(file, std::vector<char>(bytes.begin(), bytes.end() - 5));
  EXPECT_NE(load_error(file).find("offset 12 (field payload_size)"), std::string::npos) << load_error(file);

  damaged = bytes;
  damaged[bytes.size() / 2] ^= 0x10;
  write_bytes(file, damaged);
  EXPECT_NE(load_error(file).find("CRC-32 mismatch"), std::string::npos) << load_error(file);

  // A sweep naming node 5 of 2: header 24 + map level 4 + level count 8 + one level 16 + three counts
  // 24 + time 8 + pose 56 puts its graph node at offset 140.
  GlobalSlam3dState bad = small_state();
  bad.sweeps[0].graph_node = 5;
  ASSERT_TRUE(save_global_slam_3d_state(file, bad));
  EXPECT_NE(load_error(file).find("index 5 out of range (count 2) at offset 140 (field sweep.graph_node)"),
            std::string::npos)
      << load_error(file);
  bad = small_state();
  bad.sweeps[0].graph_node = 1;  // a submap node
  ASSERT_TRUE(save_global_slam_3d_state(file, bad));
  EXPECT_NE(load_error(file).find("sweep names a submap node at offset 140"), std::string::npos) << load_error(file);
  bad = small_state();
  bad.constraints[0].information(0, 1) = 0.5;  // not symmetric
  ASSERT_TRUE(save_global_slam_3d_state(file, bad));
  EXPECT_NE(load_error(file).find("field constraint.information"), std::string::npos) << load_error(file);
  std::filesystem::remove(file);
}

TEST(GlobalSlam3dState, FromStateRejectsAStateThatDoesNotFitTheOptions) {
  GlobalSlam3dOptions o = test_options();
  EXPECT_NO_THROW(GlobalSlam3d::from_state(small_state(), o));
  o.matcher.map_level = 1;  // the stored levels start at level 0
  EXPECT_THROW(GlobalSlam3d::from_state(small_state(), o), std::invalid_argument);
  GlobalSlam3dState bad = small_state();
  bad.submaps[0].sweeps = {3};
  EXPECT_THROW(GlobalSlam3d::from_state(bad, test_options()), std::invalid_argument);
  const std::filesystem::path file = temp_file("wrong_level.state");
  ASSERT_TRUE(save_global_slam_3d_state(file, small_state()));
  const Result<std::unique_ptr<GlobalSlam3d>> loaded = GlobalSlam3d::load(file, o);
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find(file.string()), std::string::npos);
  EXPECT_NE(loaded.error().message.find("level"), std::string::npos);
  std::filesystem::remove(file);
}

// The map of a drift-free pass (as good as a finished map gets), saved and loaded in localisation.
std::unique_ptr<GlobalSlam3d> localizer(const GlobalSlam3dOptions& o) {
  static const GlobalSlam3dState map = [] {
    Drive mapping(0.5, 1.08, 1.0, 0.0, true);
    GlobalSlam3d slam(test_options());
    mapping.feed({&slam}, mapping.size());
    slam.finish();
    return slam.export_state();
  }();
  const std::filesystem::path file = temp_file("localisation_map.state");
  EXPECT_TRUE(save_global_slam_3d_state(file, map));
  Result<std::unique_ptr<GlobalSlam3d>> loaded = GlobalSlam3d::load(file, o);
  std::filesystem::remove(file);
  EXPECT_TRUE(loaded);
  return loaded ? std::move(*loaded) : nullptr;
}

struct LocalizationErrors {
  double worst_m = 0.0;
  double worst_deg = 0.0;
  double worst_second_half_m = 0.0;
};

// The drifting pass localised in the map; its local frame starts at the map frame (its first
// odometry pose is the true one), so the truth is T_world_local = identity.
// Localisation ignores the submaps a sweep went into: the pass builds none.
LocalizationErrors localize(GlobalSlam3d& slam) {
  Drive pass = drifting_drive(false);
  pass.feed({&slam}, pass.size());
  const std::vector<Rigid3d> poses = slam.finish();
  EXPECT_EQ(poses.size(), pass.size());
  LocalizationErrors e;
  for (std::size_t i = 0; i < poses.size() && i < pass.size(); ++i) {
    e.worst_m = std::max(e.worst_m, position_error(poses[i], pass.truth()[i]));
    e.worst_deg = std::max(e.worst_deg, rotation_error_deg(poses[i], pass.truth()[i]));
    if (2 * i >= poses.size()) e.worst_second_half_m = std::max(e.worst_second_half_m, position_error(poses[i], pass.truth()[i]));
  }
  return e;
}

TEST(GlobalSlam3dState, LocalisesADriftingPassFromAPerturbedInitialPose) {
  GlobalSlam3dOptions o = test_options();
  o.mode = GlobalSlam3dMode::kLocalization;
  o.initial_T_world_local = Rigid3d::from_translation_rpy({0.4, -0.3, 0.0}, 0.0, 0.0, 5.0 * kDeg);
  const std::unique_ptr<GlobalSlam3d> slam = localizer(o);
  ASSERT_TRUE(slam);
  const std::size_t map_nodes = slam->pose_graph().node_count();
  const GlobalSlam3dStatistics loaded = slam->statistics();
  const std::size_t map_submaps = loaded.submaps;
  const LocalizationErrors e = localize(*slam);
  const GlobalSlam3dStatistics s = slam->statistics();
  const Drive pass = drifting_drive(false);
  EXPECT_EQ(s.localization_sweeps, pass.size());
  EXPECT_EQ(s.submaps, map_submaps);  // no submap added
  EXPECT_EQ(slam->pose_graph().node_count(), map_nodes + pass.size());
  EXPECT_GT(s.localization_matched_sweeps, s.localization_searched_sweeps / 2);
  EXPECT_EQ(s.relocalizations, 0u);
  // The odometry alone (with the initial error) is off by metres; localised, a few centimetres.
  double odometry_worst_m = 0.0;
  for (std::size_t i = 0; i < pass.size(); ++i) {
    odometry_worst_m = std::max(odometry_worst_m, position_error(o.initial_T_world_local * pass.odometry()[i], pass.truth()[i]));
  }
  EXPECT_GT(odometry_worst_m, 1.0);
  EXPECT_LT(e.worst_m, 0.08);
  EXPECT_LT(e.worst_deg, 1.0);
  EXPECT_LT(position_error(slam->T_world_local(), Rigid3d()), 0.5);  // truth: identity (drift moves it along)
  for (std::size_t i = 0; i < map_nodes; ++i) EXPECT_TRUE(slam->pose_graph().is_fixed(i)) << i;
}

// Background solves: results come back at later sweeps and re-seed the newer nodes from the newest
// solved sweep of this session (never from a loaded one, which lives in another local frame).
TEST(GlobalSlam3dState, LocalisesWithBackgroundSolves) {
  GlobalSlam3dOptions o = test_options();
  o.lockstep = false;
  o.mode = GlobalSlam3dMode::kLocalization;
  o.initial_T_world_local = Rigid3d::from_translation_rpy({-0.3, 0.4, 0.0}, 0.0, 0.0, -5.0 * kDeg);
  const std::unique_ptr<GlobalSlam3d> slam = localizer(o);
  ASSERT_TRUE(slam);
  const LocalizationErrors e = localize(*slam);
  // How many background results land before finish() depends on thread timing (on a loaded machine
  // none may), so only the final solve is certain; the margins are wider than the lockstep test's.
  EXPECT_GE(slam->statistics().optimizations, 1u);
  EXPECT_LT(e.worst_m, 0.15);
  EXPECT_LT(e.worst_deg, 2.0);
}

TEST(GlobalSlam3dState, RelocalisesWithTheWideWindowAfterRejectedSearches) {
  GlobalSlam3dOptions o = test_options();
  o.mode = GlobalSlam3dMode::kLocalization;
  // 25 deg off: outside the 16 deg search window, inside the relocalisation window.
  o.initial_T_world_local = Rigid3d::from_translation_rpy({0.5, 0.5, 0.0}, 0.0, 0.0, 25.0 * kDeg);
  o.relocalization_after_rejections = 3;
  o.relocalization_window_xy_m = 3.0;
  o.relocalization_window_deg = 35.0;
  const std::unique_ptr<GlobalSlam3d> slam = localizer(o);
  ASSERT_TRUE(slam);
  const LocalizationErrors e = localize(*slam);
  const GlobalSlam3dStatistics s = slam->statistics();
  EXPECT_GT(s.relocalizations, 0u);
  EXPECT_GT(s.localization_matched_sweeps, s.localization_searched_sweeps / 2);
  // Until the first relocalisation the pass is placed by the odometry only (tied to the first match
  // afterwards); from there on it is as good as with a close initial pose.
  EXPECT_LT(e.worst_m, 0.6);
  EXPECT_LT(e.worst_deg, 5.0);
  EXPECT_LT(e.worst_second_half_m, 0.08);

  o.relocalization_after_rejections = 0;  // never: the map is never found
  const std::unique_ptr<GlobalSlam3d> without = localizer(o);
  ASSERT_TRUE(without);
  const LocalizationErrors lost = localize(*without);
  EXPECT_EQ(without->statistics().relocalizations, 0u);
  EXPECT_EQ(without->statistics().accepted, 0u);
  EXPECT_GT(lost.worst_m, 1.0);
}

}  // namespace
}  // namespace cairn::mapping
