#include <gtest/gtest.h>

#include <cmath>

#include "cairn/mapping/evaluation/tum_trajectory.h"

namespace cairn::mapping {
namespace {

TEST(TumTrajectory, RoundTripKeepsStampsPositionsAndRotations) {
  Trajectory3d t;
  t.push_back({Time::from_seconds(1.25), Rigid3d::from_translation_rpy({1.0, -2.0, 0.5}, 0.1, -0.2, 2.5)});
  t.push_back({Time::from_seconds(1134860000.0), Rigid3d::from_translation_rpy({-3.0, 4.0, 0.0}, 0.0, 0.0, -3.0)});
  t.push_back({Time::from_seconds(1.25), Rigid3d::identity()});  // duplicate stamps are kept in order
  const Result<Trajectory3d> back = parse_tum_trajectory(format_tum_trajectory(t));
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ((*back)[i].stamp, t[i].stamp);
    EXPECT_LT(((*back)[i].T_world_sensor.translation() - t[i].T_world_sensor.translation()).norm(), 1e-7);
    EXPECT_GT(std::fabs((*back)[i].T_world_sensor.rotation().dot(t[i].T_world_sensor.rotation())), 1.0 - 1e-12);
  }
}

TEST(TumTrajectory, PlanarConversionKeepsYaw) {
  Trajectory2d planar{{Time::from_seconds(3.0), Rigid2d({1.0, 2.0}, -2.9)}};
  const Trajectory2d back = to_trajectory_2d(to_trajectory_3d(planar));
  ASSERT_EQ(back.size(), 1U);
  EXPECT_NEAR(back[0].T_world_sensor.angle_rad(), -2.9, 1e-12);
  EXPECT_NEAR(back[0].T_world_sensor.translation().y(), 2.0, 1e-12);
}

TEST(TumTrajectory, SkipsCommentsAndNormalisesQuaternions) {
  const Result<Trajectory3d> t = parse_tum_trajectory("# t x y z qx qy qz qw\n\n0 1 2 3 0 0 0 2\n");
  ASSERT_TRUE(t.ok()) << t.error().message;
  ASSERT_EQ(t->size(), 1U);
  EXPECT_NEAR((*t)[0].T_world_sensor.rotation().w(), 1.0, 1e-12);
}

TEST(TumTrajectory, RejectsShortLinesAndBadNumbersWithTheLineNumber) {
  const Result<Trajectory3d> short_line = parse_tum_trajectory("0 0 0 0 0 0 0 1\n1 2 3\n");
  ASSERT_FALSE(short_line.ok());
  EXPECT_NE(short_line.error().message.find("line 2"), std::string::npos) << short_line.error().message;
  const Result<Trajectory3d> bad = parse_tum_trajectory("0 0 x 0 0 0 0 1\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("line 1"), std::string::npos);
  EXPECT_FALSE(parse_tum_trajectory("0 0 0 0 0 0 0 0\n").ok());  // zero quaternion
}

}  // namespace
}  // namespace cairn::mapping
