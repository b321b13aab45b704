#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <optional>
#include <thread>
#include <vector>

#include "cairn/mapping/pose_graph/background_pose_graph_optimizer_2d.h"

namespace cairn::mapping {
namespace {

// A ring of n nodes with noisy initial poses, odometry around it and one closing constraint.
PoseGraph2d ring_graph(std::size_t n) {
  PoseGraph2d graph({});
  const double step = 2.0 * std::numbers::pi / static_cast<double>(n);
  const Rigid2d move({1.0, 0.0}, step);
  Rigid2d pose;
  for (std::size_t i = 0; i < n; ++i) {
    graph.add_node(PoseGraphNodeKind2d::kScan, Rigid2d(pose.translation() * 1.1, pose.angle_rad() + 0.05 * static_cast<double>(i % 3)));
    if (i > 0) graph.add_constraint({i - 1, i, move, Eigen::Matrix3d::Identity(), PoseGraphConstraintKind2d::kOdometry});
    pose = pose * move;
  }
  graph.add_constraint({n - 1, 0, move, Eigen::Matrix3d::Identity(), PoseGraphConstraintKind2d::kLoopClosure});
  return graph;
}

std::optional<std::vector<Rigid2d>> wait_for_result(BackgroundPoseGraphOptimizer2d& optimizer) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto r = optimizer.take_result()) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return std::nullopt;
}

TEST(BackgroundPoseGraphOptimizer2d, ReturnsTheSnapshotSolutionWhileTheCallerKeepsAdding) {
  PoseGraph2d graph = ring_graph(60);
  PoseGraph2d reference = graph;
  ASSERT_TRUE(reference.optimize().ok());

  BackgroundPoseGraphOptimizer2d optimizer;
  optimizer.request_optimization(graph);
  const std::size_t snapshot_nodes = graph.node_count();
  // The caller's graph moves on while the solve runs.
  for (int i = 0; i < 20; ++i) {
    const std::size_t id = graph.add_node(PoseGraphNodeKind2d::kScan, Rigid2d({static_cast<double>(i), 0.0}, 0.0));
    graph.add_constraint({id - 1, id, Rigid2d({1.0, 0.0}, 0.0), Eigen::Matrix3d::Identity(),
                          PoseGraphConstraintKind2d::kOdometry});
  }
  const auto result = wait_for_result(optimizer);
  ASSERT_TRUE(result.has_value());
  ASSERT_EQ(result->size(), snapshot_nodes);
  for (std::size_t i = 0; i < snapshot_nodes; ++i) {
    EXPECT_NEAR(((*result)[i].translation() - reference.pose(i).translation()).norm(), 0.0, 1e-9);
  }
  EXPECT_FALSE(optimizer.take_result().has_value()) << "a result is handed out once";
  ASSERT_TRUE(optimizer.last_summary().has_value());
  EXPECT_LT(optimizer.last_summary()->final_cost, optimizer.last_summary()->initial_cost);
  EXPECT_EQ(graph.node_count(), snapshot_nodes + 20);
}

TEST(BackgroundPoseGraphOptimizer2d, EveryRequestIsSolvedOrSuperseded) {
  BackgroundPoseGraphOptimizer2d optimizer;
  PoseGraph2d graph = ring_graph(40);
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

TEST(BackgroundPoseGraphOptimizer2d, DestructorJoinsWithASolvePending) {
  PoseGraph2d graph = ring_graph(200);
  const auto start = std::chrono::steady_clock::now();
  {
    BackgroundPoseGraphOptimizer2d optimizer;
    optimizer.request_optimization(graph);
    optimizer.request_optimization(graph);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
}

}  // namespace
}  // namespace cairn::mapping
