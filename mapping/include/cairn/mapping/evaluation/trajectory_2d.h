#pragma once
// A planar trajectory for evaluation: poses T_world_sensor with their time, in input order.

#include <vector>

#include "cairn/core/time.h"
#include "cairn/core/transform.h"

namespace cairn::mapping {

struct StampedPose2d {
  Time stamp;
  Rigid2d T_world_sensor;
};

using Trajectory2d = std::vector<StampedPose2d>;

}  // namespace cairn::mapping
