#pragma once
// Solves snapshots of a PoseGraph2d on a thread of its own so the mapping loop never waits for a
// solve; take_result() yields std::vector<Rigid2d>, last_summary() a PoseGraphSolveSummary2d.
// Contract (snapshots, superseded requests, thread-safety): background_pose_graph_optimizer.h.

#include "cairn/mapping/pose_graph/background_pose_graph_optimizer.h"
#include "cairn/mapping/pose_graph/pose_graph_2d.h"

namespace cairn::mapping {

using BackgroundPoseGraphOptimizer2d = BackgroundPoseGraphOptimizer<PoseGraph2d>;

}  // namespace cairn::mapping
