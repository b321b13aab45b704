#pragma once
// TUM RGB-D benchmark trajectory text (Sturm et al. 2012), one pose per line, whitespace-separated:
//
//   t x y z qx qy qz qw          (seconds, metres, unit quaternion of T_world_sensor)
//
// '#' lines and blank lines are ignored. The quaternion is normalised on reading (Error if its norm is
// below 1e-6). Poses keep the file order; stamps need not be unique or increasing (logs with quantised
// stamps are associated by index).

#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/evaluation/trajectory_2d.h"

namespace cairn::mapping {

struct StampedPose3d {
  Time stamp;
  Rigid3d T_world_sensor;
};

using Trajectory3d = std::vector<StampedPose3d>;

// Errors read "line N: <what>".
Result<Trajectory3d> parse_tum_trajectory(std::string_view text);
Result<Trajectory3d> read_tum_trajectory_file(const std::string& path);

// One line per pose: stamp with 9 decimals, position and quaternion with %.9g.
std::string format_tum_trajectory(const Trajectory3d& trajectory);
Result<void> write_tum_trajectory_file(const std::string& path, const Trajectory3d& trajectory);

// Planar <-> spatial: z = 0 and a rotation about z; back, the yaw of the rotation (z and tilt dropped).
Trajectory3d to_trajectory_3d(const Trajectory2d& trajectory);
Trajectory2d to_trajectory_2d(const Trajectory3d& trajectory);
double yaw_of(const Eigen::Quaterniond& rotation);

}  // namespace cairn::mapping
