#pragma once
// Relative-pose "relations" of the SLAM benchmark of Kümmerle et al. 2009 ("On measuring the accuracy
// of SLAM algorithms"): each relation is the reference motion from the sensor pose at t1 to the one
// at t2, expressed in the t1 frame. Text form, one per line, whitespace-separated:
//
//   t1 t2 x y z roll pitch yaw          (seconds, metres, radians)
//
// '#' lines and blank lines are ignored. For 2D only x, y and yaw are used; z, roll and pitch are
// read and kept so a caller can check they are zero.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/evaluation/trajectory_2d.h"

namespace cairn::mapping {

struct PoseRelation2d {
  Time first_stamp;
  Time second_stamp;
  Rigid2d T_first_second;   // reference motion, x y yaw
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

// Errors read "line N: <what>".
Result<std::vector<PoseRelation2d>> parse_pose_relations(std::string_view text);
Result<std::vector<PoseRelation2d>> read_pose_relations_file(const std::string& path);

// One relation for every pair of poses (i, i + step) of a reference trajectory, i = 0, 1, ... while
// i + step < size (overlapping pairs; step 1 = consecutive scans). step 0 yields nothing.
std::vector<PoseRelation2d> relations_from_trajectory(const Trajectory2d& reference, std::size_t step);

// Writes relations in the text form above (yaw in radians, %.9g).
std::string format_pose_relations(const std::vector<PoseRelation2d>& relations);

}  // namespace cairn::mapping
