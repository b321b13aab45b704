// The commanded drive (robot.drive: commanded): the tracks follow pushed target speeds with the
// acceleration limit, stop after the command timeout, and a run is repeatable for the same commands.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "cairn/sim/trajectory.h"

namespace cairn::sim {
namespace {

RobotOptions commanded_robot() {
  RobotOptions robot;
  robot.drive = DriveMode::kCommanded;
  robot.track_width_m = 0.5;
  robot.command_timeout_s = 0.5;
  robot.max_track_acceleration_m_s2 = 2.0;
  return robot;
}

// Both drives at `left`/`right` every 0.1 s over [from_s, until_s), as cairnd's 10 Hz setpoints.
void drive(Trajectory& trajectory, double from_s, double until_s, double left, double right) {
  for (double t = from_s; t < until_s - 1e-9; t += 0.1) {
    trajectory.extend_to(t);
    trajectory.push_command({t, true, left});
    trajectory.push_command({t, false, right});
  }
}

TEST(CommandedDrive, DrivesStraightAtTheCommandedSpeedAndStopsAfterTheTimeout) {
  World world;
  world.commit();
  const RobotOptions robot = commanded_robot();
  Trajectory trajectory(world, robot, 5.0, 1);
  drive(trajectory, 0.0, 2.0, 0.4, 0.4);
  trajectory.extend_to(5.0);
  // Ramp of 0.2 s to 0.4 m/s loses 0.04 m; the last command at 1.9 s holds until 2.4 s, then a 0.2 s ramp.
  EXPECT_NEAR(trajectory.pose(2.0).translation().x(), 0.4 * 2.0 - 0.04, 0.005);
  EXPECT_NEAR(trajectory.pose(5.0).translation().x(), 0.4 * 2.4 - 0.04 + 0.04, 0.005);
  EXPECT_NEAR(trajectory.pose(5.0).translation().y(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(trajectory.pose(3.0).translation().x(), trajectory.pose(5.0).translation().x()) << "stopped";
  EXPECT_NEAR(trajectory.at(1.0).left_track_m_s, 0.4, 1e-9) << "the encoders see the drive speed";
  EXPECT_EQ(trajectory.at(4.0).left_track_m_s, 0.0);
  EXPECT_EQ(trajectory.commands_received(), 40U);
}

TEST(CommandedDrive, OppositeTrackSpeedsTurnOnTheSpot) {
  World world;
  world.commit();
  const RobotOptions robot = commanded_robot();
  Trajectory trajectory(world, robot, 3.0, 1);
  drive(trajectory, 0.0, 1.0, -0.2, 0.2);
  trajectory.extend_to(3.0);
  // ω = (v_r − v_l) / width = 0.8 rad/s for 1.4 s (timeout) less the two 0.1 s ramps' halves.
  const Eigen::Vector3d rpy = trajectory.pose(3.0).rotation().toRotationMatrix().eulerAngles(0, 1, 2);
  const double yaw = std::atan2(std::sin(rpy.z()), std::cos(rpy.z()));
  EXPECT_NEAR(std::abs(yaw), 0.8 * 1.4, 0.01);
  EXPECT_NEAR(trajectory.pose(3.0).translation().head<2>().norm(), 0.0, 1e-9);
}

TEST(CommandedDrive, SpeedsAreClampedAndTheSameCommandsRepeatTheRun) {
  World world;
  world.commit();
  RobotOptions robot = commanded_robot();
  robot.max_track_speed_m_s = 0.5;
  Trajectory a(world, robot, 2.0, 7);
  Trajectory b(world, robot, 2.0, 7);
  drive(a, 0.0, 2.0, 3.0, 2.0);
  drive(b, 0.0, 2.0, 3.0, 2.0);
  a.extend_to(2.0);
  b.extend_to(2.0);
  EXPECT_NEAR(a.at(1.5).left_track_m_s, 0.5, 1e-9);
  EXPECT_NEAR(a.at(1.5).right_track_m_s, 0.5, 1e-9);
  for (double t = 0.0; t <= 2.0; t += 0.25) {
    EXPECT_EQ(a.pose(t).translation(), b.pose(t).translation()) << t;
  }
}

TEST(CommandedDrive, AQueryBeyondTheComputedMotionIsRefused) {
  World world;
  world.commit();
  Trajectory trajectory(world, commanded_robot(), 2.0, 1);
  trajectory.extend_to(0.5);
  EXPECT_NO_THROW((void)trajectory.pose(0.5));
  EXPECT_THROW((void)trajectory.pose(0.6), std::logic_error);
  trajectory.extend_to(10.0);  // clamped to the run
  EXPECT_NO_THROW((void)trajectory.pose(10.0));
}

}  // namespace
}  // namespace cairn::sim
