// The profile's loop_closure state keys (save_state, load_state, localize, initial_pose): read, paths
// resolved against the profile's folder, and the combinations cairnd cannot run rejected at load.

#include <array>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFolder = "cairn_profile_loop_closure_state";

fs::path write_profile(const std::string& name, const std::string& loop_closure) {
  return cairn::testing::write_test_profile(kFolder, name, cairn::testing::imu_only_profile(loop_closure));
}

std::string error_of(const fs::path& path) { return cairn::testing::profile_load_error(path); }

TEST(ProfileLoopClosureState, NoStateFilesByDefault) {
  const RobotProfile p = load_robot_profile(write_profile("default", "loop_closure:\n  enabled: true\n"));
  EXPECT_TRUE(p.loop_closure.save_state.empty());
  EXPECT_TRUE(p.loop_closure.load_state.empty());
  EXPECT_FALSE(p.loop_closure.localize);
  EXPECT_FALSE(p.loop_closure.initial_pose);  // unknown start: the global search places it
  EXPECT_EQ(p.loop_closure.global_search_after_rejections, 0);
}

TEST(ProfileLoopClosureState, KeysAreReadAndRelativePathsResolveAgainstTheProfileFolder) {
  const fs::path profile = write_profile("keys", R"(loop_closure:
  enabled: true
  save_state: maps/out.state
  load_state: /var/lib/cairn/hall.state
  localize: true
  initial_pose: [1.5, -2, 0.25, 90]
  global_search_after_rejections: 30
)");
  const RobotProfile p = load_robot_profile(profile);
  const LoopClosureOptions& l = p.loop_closure;
  EXPECT_EQ(l.save_state, profile.parent_path() / "maps/out.state");
  EXPECT_EQ(l.load_state, fs::path("/var/lib/cairn/hall.state"));  // absolute: as written
  EXPECT_TRUE(l.localize);
  ASSERT_TRUE(l.initial_pose);
  EXPECT_EQ(*l.initial_pose, (std::array<double, 4>{1.5, -2.0, 0.25, 90.0}));
  EXPECT_EQ(l.global_search_after_rejections, 30);
}

TEST(ProfileLoopClosureState, RelativeLoadStateResolvesToo) {
  const fs::path profile = write_profile("relative_load", "loop_closure:\n  enabled: true\n  load_state: hall.state\n");
  const RobotProfile p = load_robot_profile(profile);
  EXPECT_EQ(p.loop_closure.load_state, profile.parent_path() / "hall.state");
  EXPECT_FALSE(p.loop_closure.localize);  // continue mapping in it
}

TEST(ProfileLoopClosureState, LocalizeWithoutLoadStateIsRejectedNamingTheKey) {
  const std::string e = error_of(write_profile("no_map", "loop_closure:\n  enabled: true\n  localize: true\n"));
  EXPECT_NE(e.find("localize"), std::string::npos) << e;
  EXPECT_NE(e.find("load_state"), std::string::npos) << e;
  EXPECT_NE(e.find(":10:"), std::string::npos) << e;  // line of `localize`
}

TEST(ProfileLoopClosureState, StateFilesWithoutLoopClosureAreRejected) {
  const std::string e = error_of(write_profile("disabled", "loop_closure:\n  enabled: false\n  save_state: a.state\n"));
  EXPECT_NE(e.find("save_state"), std::string::npos) << e;
  EXPECT_NE(e.find("enabled: true"), std::string::npos) << e;
}

TEST(ProfileLoopClosureState, WrongTypesAreRejected) {
  const std::string pose =
      error_of(write_profile("pose_length", "loop_closure:\n  enabled: true\n  initial_pose: [1, 2, 3]\n"));
  EXPECT_NE(pose.find("initial_pose"), std::string::npos) << pose;
  const std::string pose_text =
      error_of(write_profile("pose_text", "loop_closure:\n  enabled: true\n  initial_pose: [1, 2, 3, north]\n"));
  EXPECT_NE(pose_text.find("initial_pose"), std::string::npos) << pose_text;
  const std::string rejections = error_of(
      write_profile("rejections", "loop_closure:\n  enabled: true\n  global_search_after_rejections: -1\n"));
  EXPECT_NE(rejections.find("global_search_after_rejections"), std::string::npos) << rejections;
  const std::string localize =
      error_of(write_profile("localize_text", "loop_closure:\n  enabled: true\n  load_state: a.state\n  localize: maybe\n"));
  EXPECT_NE(localize.find("localize"), std::string::npos) << localize;
  const std::string path = error_of(write_profile("path_list", "loop_closure:\n  enabled: true\n  save_state: [a, b]\n"));
  EXPECT_NE(path.find("save_state"), std::string::npos) << path;
}

}  // namespace
}  // namespace cairn::daemon
