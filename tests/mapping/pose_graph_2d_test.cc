#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/pose_graph/pose_graph_2d.h"

namespace cairn::mapping {
namespace {

constexpr double kPi = std::numbers::pi;

// A 10 m x 10 m square driven counter-clockwise in 1 m steps, `laps` times, ending where it started.
std::vector<Rigid2d> square_trajectory(int laps) {
  std::vector<Rigid2d> poses{Rigid2d({0.0, 0.0}, 0.0)};
  for (int side = 0; side < 4 * laps; ++side) {
    for (int step = 0; step < 10; ++step) {
      poses.push_back(poses.back() * Rigid2d({1.0, 0.0}, step == 9 ? kPi / 2 : 0.0));
    }
  }
  return poses;
}

struct OdometryModel {
  double scale = 1.03;               // translation scale error
  double heading_bias_rad = 0.015;   // added to every step's rotation
  double noise_sigma_m = 0.0;        // zero-mean noise per step (fixed seed)
  double noise_sigma_rad = 0.0;
  Eigen::Vector3d information{100.0, 100.0, 400.0};
};

// Odometry chained into the initial guess.
struct DriftingGraph {
  std::vector<Rigid2d> truth;
  PoseGraph2d graph;
  Eigen::Matrix3d loop_information = Eigen::Vector3d(100.0, 100.0, 400.0).asDiagonal();
  DriftingGraph(const PoseGraph2dOptions& options, int laps, const OdometryModel& model)
      : truth(square_trajectory(laps)), graph(options) {
    std::mt19937 rng(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    Rigid2d estimate = truth.front();
    graph.add_node(PoseGraphNodeKind2d::kScan, estimate);
    for (std::size_t i = 1; i < truth.size(); ++i) {
      const Rigid2d rel = truth[i - 1].inverse() * truth[i];
      const Eigen::Vector2d noise(model.noise_sigma_m * n01(rng), model.noise_sigma_m * n01(rng));
      const Rigid2d measured(model.scale * rel.translation() + noise,
                             rel.angle_rad() + model.heading_bias_rad + model.noise_sigma_rad * n01(rng));
      estimate = estimate * measured;
      graph.add_node(PoseGraphNodeKind2d::kScan, estimate);
      graph.add_constraint({i - 1, i, measured, model.information.asDiagonal(), PoseGraphConstraintKind2d::kOdometry});
    }
  }
  void add_loop_closure(std::size_t from, std::size_t to, const Rigid2d& T_from_to) {
    graph.add_constraint({from, to, T_from_to, loop_information, PoseGraphConstraintKind2d::kLoopClosure});
  }
  double mean_position_error() const {
    double sum = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) sum += (graph.pose(i).translation() - truth[i].translation()).norm();
    return sum / static_cast<double>(truth.size());
  }
};

TEST(PoseGraph2d, ALoopClosureRemovesMostOfTheOdometryDrift) {
  DriftingGraph g({}, 1, OdometryModel{});
  const double before = g.mean_position_error();
  const std::size_t last = g.truth.size() - 1;
  g.add_loop_closure(0, last, g.truth[0].inverse() * g.truth[last]);
  const auto summary = g.graph.optimize();
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  const double after = g.mean_position_error();
  EXPECT_GT(before, 1.0);
  EXPECT_LT(after, 0.2 * before) << "before " << before << " after " << after;
  EXPECT_LT(summary->final_cost, summary->initial_cost);
  EXPECT_GT(summary->iterations, 0);
  // Node 0 is fixed by default.
  EXPECT_EQ(g.graph.pose(0).translation(), Eigen::Vector2d::Zero());
  EXPECT_EQ(g.graph.pose(0).angle_rad(), 0.0);
}

// Two laps of noisy odometry (information consistent with the noise) with a correct loop closure
// every fourth node of the second lap, plus one closure that claims the far corner (10, 10) is the
// start.
TEST(PoseGraph2d, HuberLossDownWeightsAWrongLoopClosure) {
  const auto solve = [](double huber_scale, bool with_outlier) {
    PoseGraph2dOptions options;
    options.huber_scale = huber_scale;
    OdometryModel model;
    model.scale = 1.0;
    model.heading_bias_rad = 0.0;
    model.noise_sigma_m = 0.02;
    model.noise_sigma_rad = 0.01;
    model.information = Eigen::Vector3d(2500.0, 2500.0, 1e4);
    DriftingGraph g(options, 2, model);
    g.loop_information = Eigen::Vector3d(400.0, 400.0, 1e4).asDiagonal();
    const std::size_t lap = 40;
    for (std::size_t i = lap; i < g.truth.size(); i += 4) {
      g.add_loop_closure(i - lap, i, g.truth[i - lap].inverse() * g.truth[i]);
    }
    if (with_outlier) g.add_loop_closure(0, 20, Rigid2d({0.0, 0.0}, 0.0));
    EXPECT_TRUE(g.graph.optimize().ok());
    return g.mean_position_error();
  };
  const double clean = solve(1.0, false);
  const double robust = solve(1.0, true);
  const double plain = solve(0.0, true);
  EXPECT_LT(clean, 0.3);
  EXPECT_GT(plain, 1.0) << "the outlier should wreck a plain least-squares solve";
  EXPECT_LT(robust, 0.25 * plain) << "robust " << robust << " plain " << plain;
  EXPECT_LT(robust, clean + 0.1) << "robust " << robust << " clean " << clean;
}

TEST(PoseGraph2d, ResidualWrapsTheAngleDifference) {
  PoseGraphConstraint2d c{0, 1, Rigid2d({1.0, 0.0}, kPi - 0.01), Eigen::Matrix3d::Identity(),
                          PoseGraphConstraintKind2d::kOdometry};
  const Rigid2d from({0.0, 0.0}, 0.0);
  const Rigid2d to({1.0, 0.0}, -kPi + 0.01);
  const Eigen::Vector3d r = pose_graph_residual_2d(c, from, to);
  EXPECT_NEAR(r.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.y(), 0.0, 1e-12);
  EXPECT_NEAR(r.z(), -0.02, 1e-9);
}

TEST(PoseGraph2d, ResidualIsWhitenedByTheSquareRootOfTheInformation) {
  PoseGraphConstraint2d c{0, 1, Rigid2d({1.0, 0.0}, 0.0), Eigen::Vector3d(4.0, 9.0, 16.0).asDiagonal(),
                          PoseGraphConstraintKind2d::kLoopClosure};
  // `to` seen from `from` (rotated by 90 degrees) is at (0.5, -0.5), angle 0.1.
  const Rigid2d from({1.0, 1.0}, kPi / 2);
  const Rigid2d to({1.5, 1.5}, kPi / 2 + 0.1);
  const Eigen::Vector3d r = pose_graph_residual_2d(c, from, to);
  EXPECT_NEAR(r.x(), 2.0 * (1.0 - 0.5), 1e-12);
  EXPECT_NEAR(r.y(), 3.0 * (0.0 + 0.5), 1e-12);
  EXPECT_NEAR(r.z(), 4.0 * (0.0 - 0.1), 1e-12);
}

TEST(PoseGraph2d, RejectsConstraintsOnMissingNodes) {
  PoseGraph2d graph({});
  graph.add_node(PoseGraphNodeKind2d::kSubmap, Rigid2d());
  graph.add_node(PoseGraphNodeKind2d::kScan, Rigid2d({1.0, 0.0}, 0.0));
  EXPECT_THROW(graph.add_constraint({0, 2, Rigid2d(), Eigen::Matrix3d::Identity(), PoseGraphConstraintKind2d::kOdometry}),
               std::out_of_range);
  EXPECT_THROW(graph.add_constraint({0, 1, Rigid2d(), -Eigen::Matrix3d::Identity(), PoseGraphConstraintKind2d::kOdometry}),
               std::invalid_argument);
  EXPECT_THROW(graph.set_fixed(5), std::out_of_range);
  EXPECT_THROW(static_cast<void>(graph.pose(2)), std::out_of_range);
  EXPECT_EQ(graph.constraint_count(), 0u);
  EXPECT_EQ(graph.kind(0), PoseGraphNodeKind2d::kSubmap);
}

TEST(PoseGraph2d, FixedNodesStayAndFreeNodesFollowTheConstraints) {
  PoseGraph2d graph({});
  graph.add_node(PoseGraphNodeKind2d::kSubmap, Rigid2d({0.0, 0.0}, 0.0));
  graph.add_node(PoseGraphNodeKind2d::kScan, Rigid2d({0.0, 0.0}, 0.0));
  graph.add_node(PoseGraphNodeKind2d::kScan, Rigid2d({5.0, 5.0}, 1.0));  // unconstrained
  graph.add_constraint({0, 1, Rigid2d({2.0, 1.0}, 0.5), Eigen::Matrix3d::Identity(), PoseGraphConstraintKind2d::kLocalMatch});
  const auto s = graph.optimize();
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->converged);
  EXPECT_NEAR(graph.pose(1).translation().x(), 2.0, 1e-6);
  EXPECT_NEAR(graph.pose(1).translation().y(), 1.0, 1e-6);
  EXPECT_NEAR(graph.pose(1).angle_rad(), 0.5, 1e-6);
  EXPECT_EQ(graph.pose(2).translation(), Eigen::Vector2d(5.0, 5.0));
  // Fix node 1 instead of 0: node 0 moves.
  graph.set_fixed(0, false);
  graph.set_fixed(1);
  graph.set_pose(1, Rigid2d({3.0, 1.0}, 0.5));
  ASSERT_TRUE(graph.optimize().ok());
  EXPECT_NEAR(graph.pose(0).translation().x(), 1.0, 1e-6);
  EXPECT_NEAR(graph.pose(0).translation().y(), 0.0, 1e-6);
}

}  // namespace
}  // namespace cairn::mapping
