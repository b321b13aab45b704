#pragma once
// Solves snapshots of a PoseGraph3d on a thread of its own so the mapping loop never waits for a
// solve; take_result() yields std::vector<Rigid3d>, last_summary() a PoseGraphSolveSummary3d.
// Contract (snapshots, superseded requests, thread-safety): background_pose_graph_optimizer.h.

#include "cairn/mapping/pose_graph/background_pose_graph_optimizer.h"
#include "cairn/mapping/pose_graph/pose_graph_3d.h"

namespace cairn::mapping {

using BackgroundPoseGraphOptimizer3d = BackgroundPoseGraphOptimizer<PoseGraph3d>;

}  // namespace cairn::mapping
