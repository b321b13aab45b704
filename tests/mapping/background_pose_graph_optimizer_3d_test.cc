#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <optional>
#include <thread>
#include <vector>

#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_3d.h"

namespace cairn::mapping {
namespace {

// A helix of n nodes (one turn, climbing 0.1 m per step) with distorted initial poses, odometry
// along it and one closing constraint back to node 0.
PoseGraph3d helix_graph(std::size_t n) {
  PoseGraph3d graph({});
  const double step_rad = 2.0 * std::numbers::pi / static_cast<double>(n);
  const Rigid3d move = Rigid3d::from_translation_rpy({1.0, 0.0, 0.1}, 0.0, 0.0, step_rad);
  const Rigid3d distortion = Rigid3d::from_translation_rpy({0.0, 0.0, 0.0}, 0.03, -0.02, 0.05);
  Rigid3d pose;
  for (std::size_t i = 0; i < n; ++i) {
    const Rigid3d seed(pose.translation() * 1.1, (i % 3 == 0 ? pose : pose * distortion).rotation());
    graph.add_node(PoseGraphNodeKind3d::kScan, seed);
    if (i > 0) graph.add_constraint({i - 1, i, move, Matrix6d::Identity(), PoseGraphConstraintKind3d::kOdometry});
    pose = pose * move;
  }
  graph.add_constraint({n - 1, 0, move * Rigid3d({0.0, 0.0, -0.1 * static_cast<double>(n)}, Eigen::Quaterniond::Identity()),
                        Matrix6d::Identity(), PoseGraphConstraintKind3d::kLoopClosure});
  return graph;
}

std::optional<std::vector<Rigid3d>> wait_for_result(BackgroundPoseGraphOptimizer3d& optimizer) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto r = optimizer.take_result()) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return std::nullopt;
}

TEST(BackgroundPoseGraphOptimizer3d, ReturnsTheSnapshotSolutionWhileTheCallerKeepsAdding) {
  PoseGraph3d graph = helix_graph(60);
  PoseGraph3d reference = graph;
  ASSERT_TRUE(reference.optimize().ok());

  BackgroundPoseGraphOptimizer3d optimizer;
  optimizer.request_optimization(graph);
  const std::size_t snapshot_nodes = graph.node_count();
  const std::vector<Rigid3d> caller_poses = graph.poses();
  // The caller's graph moves on while the solve runs.
  for (int i = 0; i < 20; ++i) {
    const std::size_t id = graph.add_node(
        PoseGraphNodeKind3d::kScan, Rigid3d({static_cast<double>(i), 0.0, 0.0}, Eigen::Quaterniond::Identity()));
    graph.add_constraint({id - 1, id, Rigid3d({1.0, 0.0, 0.0}, Eigen::Quaterniond::Identity()), Matrix6d::Identity(),
                          PoseGraphConstraintKind3d::kOdometry});
  }
  const auto result = wait_for_result(optimizer);
  ASSERT_TRUE(result.has_value());
  ASSERT_EQ(result->size(), snapshot_nodes);
  for (std::size_t i = 0; i < snapshot_nodes; ++i) {
    EXPECT_NEAR(((*result)[i].translation() - reference.pose(i).translation()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(((*result)[i].rotation().coeffs() - reference.pose(i).rotation().coeffs()).norm(), 0.0, 1e-9);
  }
  EXPECT_FALSE(optimizer.take_result().has_value()) << "a result is handed out once";
  ASSERT_TRUE(optimizer.last_summary().has_value());
  EXPECT_LT(optimizer.last_summary()->final_cost, optimizer.last_summary()->initial_cost);
  EXPECT_FALSE(optimizer.last_error().has_value());
  // The caller's own graph was neither solved nor lost its additions.
  EXPECT_EQ(graph.node_count(), snapshot_nodes + 20);
  for (std::size_t i = 0; i < snapshot_nodes; ++i) {
    EXPECT_EQ(graph.pose(i).translation(), caller_poses[i].translation());
  }
}

TEST(BackgroundPoseGraphOptimizer3d, EveryRequestIsSolvedOrSuperseded) {
  BackgroundPoseGraphOptimizer3d optimizer;
  PoseGraph3d graph = helix_graph(40);
  for (int i = 0; i < 5; ++i) optimizer.request_optimization(graph);
  optimizer.wait_idle();
  EXPECT_FALSE(optimizer.busy());
  EXPECT_EQ(optimizer.completed_count() + optimizer.superseded_count(), 5u);
  EXPECT_GE(optimizer.completed_count(), 1u);
  EXPECT_EQ(optimizer.failed_count(), 0u);
  const auto result = optimizer.take_result();
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->size(), 40u);
}

TEST(BackgroundPoseGraphOptimizer3d, DestructorJoinsWithASolvePending) {
  PoseGraph3d graph = helix_graph(200);
  const auto start = std::chrono::steady_clock::now();
  {
    BackgroundPoseGraphOptimizer3d optimizer;
    optimizer.request_optimization(graph);
    optimizer.request_optimization(graph);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}

}  // namespace
}  // namespace cairn::mapping
