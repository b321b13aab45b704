#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "cairn/mapping/pose_graph/pose_graph_3d.h"

namespace cairn::mapping {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kNodesPerLap = 40;

using Vector6d = Eigen::Matrix<double, 6, 1>;

Matrix6d diagonal_information(double translation, double rotation) {
  Vector6d d;
  d << translation, translation, translation, rotation, rotation, rotation;
  return d.asDiagonal();
}

// A 10 m x 10 m square driven counter-clockwise in 1 m steps, `laps` times, ending where it
// started. Heading turns by 90 degrees at each corner; height, roll and pitch undulate with the lap
// so every node has a full 3D pose and the loop closes exactly.
std::vector<Rigid3d> square_trajectory_3d(int laps) {
  const Eigen::Vector2d corners[4] = {{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}, {0.0, 10.0}};
  std::vector<Rigid3d> poses;
  for (std::size_t k = 0; k <= kNodesPerLap * static_cast<std::size_t>(laps); ++k) {
    const std::size_t on_lap = k % kNodesPerLap;
    const std::size_t side = on_lap / 10;
    const double along = static_cast<double>(on_lap % 10) / 10.0;
    const Eigen::Vector2d xy = corners[side] + along * (corners[(side + 1) % 4] - corners[side]);
    const double phase = 2.0 * kPi * static_cast<double>(on_lap) / static_cast<double>(kNodesPerLap);
    poses.push_back(Rigid3d::from_translation_rpy(Eigen::Vector3d(xy.x(), xy.y(), 0.5 * std::sin(phase)),
                                                  0.08 * std::sin(2.0 * phase), 0.06 * std::cos(phase),
                                                  static_cast<double>(side) * kPi / 2.0));
  }
  return poses;
}

Eigen::Quaterniond small_rotation(double roll_rad, double pitch_rad, double yaw_rad) {
  return Rigid3d::from_translation_rpy(Eigen::Vector3d::Zero(), roll_rad, pitch_rad, yaw_rad).rotation();
}

double rotation_angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

struct OdometryModel {
  double scale = 1.03;                                      // translation scale error
  Eigen::Quaterniond bias = small_rotation(0.004, -0.003, 0.015);  // right-multiplied onto every step
  double noise_sigma_m = 0.0;                               // zero-mean noise per step and axis (fixed seed)
  double noise_sigma_rad = 0.0;
  Matrix6d information = diagonal_information(100.0, 400.0);
};

// Odometry chained into the initial guess; `consistent_odometry` stores the true relative poses as
// the constraints (the initial guess still drifts), so the true trajectory is the exact optimum.
struct DriftingGraph3d {
  std::vector<Rigid3d> truth;
  PoseGraph3d graph;
  Matrix6d loop_information = diagonal_information(100.0, 400.0);
  DriftingGraph3d(const PoseGraph3dOptions& options, int laps, const OdometryModel& model,
                  bool consistent_odometry = false)
      : truth(square_trajectory_3d(laps)), graph(options) {
    std::mt19937 rng(7);
    std::normal_distribution<double> n01(0.0, 1.0);
    Rigid3d estimate = truth.front();
    graph.add_node(PoseGraphNodeKind3d::kScan, estimate);
    for (std::size_t i = 1; i < truth.size(); ++i) {
      const Rigid3d rel = truth[i - 1].inverse() * truth[i];
      const Eigen::Vector3d noise_m = model.noise_sigma_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      const Eigen::Vector3d noise_rad = model.noise_sigma_rad * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      const Rigid3d measured(model.scale * rel.translation() + noise_m,
                             rel.rotation() * model.bias * small_rotation(noise_rad.x(), noise_rad.y(), noise_rad.z()));
      estimate = estimate * measured;
      graph.add_node(PoseGraphNodeKind3d::kScan, estimate);
      graph.add_constraint({i - 1, i, consistent_odometry ? rel : measured, model.information,
                            PoseGraphConstraintKind3d::kOdometry});
    }
  }
  void add_true_loop_closure(std::size_t from, std::size_t to) {
    add_loop_closure(from, to, truth[from].inverse() * truth[to]);
  }
  void add_loop_closure(std::size_t from, std::size_t to, const Rigid3d& T_from_to) {
    graph.add_constraint({from, to, T_from_to, loop_information, PoseGraphConstraintKind3d::kLoopClosure});
  }
  double mean_position_error() const {
    double sum = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) sum += (graph.pose(i).translation() - truth[i].translation()).norm();
    return sum / static_cast<double>(truth.size());
  }
  double max_rotation_error_rad() const {
    double worst = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      worst = std::max(worst, rotation_angle_between(graph.pose(i).rotation(), truth[i].rotation()));
    }
    return worst;
  }
};

TEST(PoseGraph3d, ResidualIsZeroAtTheMeasurement) {
  const Rigid3d from = Rigid3d::from_translation_rpy({1.0, -2.0, 0.5}, 0.3, -0.2, 2.5);
  const Rigid3d to = Rigid3d::from_translation_rpy({4.0, 1.0, -0.5}, -0.1, 0.4, -2.9);
  Matrix6d information = diagonal_information(50.0, 200.0);
  information(0, 4) = information(4, 0) = 3.0;
  const PoseGraphConstraint3d c{0, 1, from.inverse() * to, information, PoseGraphConstraintKind3d::kLoopClosure};
  EXPECT_LT(pose_graph_residual_3d(c, from, to).norm(), 1e-9);
  // q and -q are the same rotation.
  const Rigid3d to_flipped(to.translation(), Eigen::Quaterniond(-to.rotation().coeffs()));
  EXPECT_LT(pose_graph_residual_3d(c, from, to_flipped).norm(), 1e-9);
}

TEST(PoseGraph3d, ResidualMatchesAHandComputedValue) {
  Vector6d d;
  d << 4.0, 9.0, 16.0, 25.0, 36.0, 49.0;
  // The measurement claims `to` 1 m ahead, rolled by 0.2 rad.
  const PoseGraphConstraint3d c{0, 1, Rigid3d({1.0, 0.0, 0.0}, small_rotation(0.2, 0.0, 0.0)),
                                d.asDiagonal(), PoseGraphConstraintKind3d::kLoopClosure};
  // `from` yawed by 90 degrees; `to` seen from `from` sits at (0.5, -0.5, 0.2), rotated by
  // roll 0.2 then pitch 0.1 about its own axes, so the rotation error is pitch 0.1.
  const Rigid3d from({1.0, 1.0, 0.0}, small_rotation(0.0, 0.0, kPi / 2));
  const Rigid3d to({1.5, 1.5, 0.2}, from.rotation() * small_rotation(0.2, 0.0, 0.0) * small_rotation(0.0, 0.1, 0.0));
  const Vector6d r = pose_graph_residual_3d(c, from, to);
  EXPECT_NEAR(r[0], 2.0 * (0.5 - 1.0), 1e-12);
  EXPECT_NEAR(r[1], 3.0 * (-0.5 - 0.0), 1e-12);
  EXPECT_NEAR(r[2], 4.0 * (0.2 - 0.0), 1e-12);
  EXPECT_NEAR(r[3], 0.0, 1e-12);
  EXPECT_NEAR(r[4], 6.0 * 0.1, 1e-12);
  EXPECT_NEAR(r[5], 0.0, 1e-12);
}

TEST(PoseGraph3d, WhitenedResidualSquaredIsTheMahalanobisDistance) {
  Eigen::Matrix<double, 6, 6> a;
  a << 1.0, 0.2, 0.0, 0.1, 0.0, 0.3,  //
      0.0, 2.0, 0.4, 0.0, 0.1, 0.0,   //
      0.3, 0.0, 1.5, 0.0, 0.2, 0.1,   //
      0.0, 0.1, 0.0, 3.0, 0.0, 0.4,   //
      0.2, 0.0, 0.1, 0.0, 2.5, 0.0,   //
      0.0, 0.3, 0.0, 0.2, 0.0, 1.2;
  const Matrix6d information = a.transpose() * a + 0.5 * Matrix6d::Identity();
  const Rigid3d from = Rigid3d::from_translation_rpy({0.0, 0.0, 0.0}, 0.1, 0.2, 0.3);
  const Rigid3d to = Rigid3d::from_translation_rpy({1.0, 0.5, 0.2}, 0.15, 0.1, 0.5);
  const Rigid3d measured = Rigid3d::from_translation_rpy({0.9, 0.4, 0.0}, 0.0, 0.0, 0.1);
  PoseGraphConstraint3d c{0, 1, measured, Matrix6d::Identity(), PoseGraphConstraintKind3d::kOdometry};
  const Vector6d e = pose_graph_residual_3d(c, from, to);  // identity information: the raw error
  c.information = information;
  const Vector6d r = pose_graph_residual_3d(c, from, to);
  EXPECT_NEAR(r.squaredNorm(), e.dot(information * e), 1e-10);
  EXPECT_GT(e.norm(), 0.1);
}

TEST(PoseGraph3d, ALoopClosureRemovesMostOfTheOdometryDrift) {
  DriftingGraph3d g({}, 1, OdometryModel{});
  const double before = g.mean_position_error();
  const double rotation_before = g.max_rotation_error_rad();
  const Rigid3d first_before = g.graph.pose(0);
  g.add_true_loop_closure(0, g.truth.size() - 1);
  const auto summary = g.graph.optimize();
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  const double after = g.mean_position_error();
  EXPECT_GT(before, 1.0);
  EXPECT_LT(after, 0.2 * before) << "before " << before << " after " << after;
  EXPECT_LT(g.max_rotation_error_rad(), 0.1 * rotation_before);
  EXPECT_LT(summary->final_cost, summary->initial_cost);
  EXPECT_GT(summary->iterations, 0);
  // Node 0 is fixed by default: the gauge does not move.
  EXPECT_EQ(g.graph.pose(0).translation(), first_before.translation());
  EXPECT_EQ(g.graph.pose(0).rotation().coeffs(), first_before.rotation().coeffs());
}

// Constraints that agree with the truth, started from the drifted chain: the solver must find the
// truth itself (checks the Jacobians, the quaternion manifold and the frame conventions).
TEST(PoseGraph3d, RecoversTheTrueTrajectoryFromADriftedInitialGuess) {
  OdometryModel model;
  model.scale = 1.05;
  model.bias = small_rotation(0.01, -0.01, 0.03);
  DriftingGraph3d g({}, 1, model, /*consistent_odometry=*/true);
  g.add_true_loop_closure(0, g.truth.size() - 1);
  g.add_true_loop_closure(0, 20);
  const double before = g.mean_position_error();
  const auto summary = g.graph.optimize();
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_TRUE(summary->converged);
  EXPECT_GT(before, 2.0);
  EXPECT_LT(g.mean_position_error(), 1e-6);
  EXPECT_LT(g.max_rotation_error_rad(), 1e-6);
}

// Two laps of noisy odometry (information consistent with the noise) with a correct loop closure
// every fourth node of the second lap, plus one closure that claims the far corner (10, 10) is the
// start.
TEST(PoseGraph3d, HuberLossDownWeightsAWrongLoopClosure) {
  const auto solve = [](double huber_scale, bool with_outlier) {
    PoseGraph3dOptions options;
    options.huber_scale = huber_scale;
    OdometryModel model;
    model.scale = 1.0;
    model.bias = Eigen::Quaterniond::Identity();
    model.noise_sigma_m = 0.02;
    model.noise_sigma_rad = 0.005;
    model.information = diagonal_information(2500.0, 4e4);
    DriftingGraph3d g(options, 2, model);
    g.loop_information = diagonal_information(400.0, 1e4);
    for (std::size_t i = kNodesPerLap; i < g.truth.size(); i += 4) g.add_true_loop_closure(i - kNodesPerLap, i);
    if (with_outlier) g.add_loop_closure(0, 20, Rigid3d());
    const auto summary = g.graph.optimize();
    EXPECT_TRUE(summary.ok());
    return std::pair{g.mean_position_error(), g.max_rotation_error_rad()};
  };
  const auto [clean, clean_rotation] = solve(1.0, false);
  const auto [robust, robust_rotation] = solve(1.0, true);
  const auto [plain, plain_rotation] = solve(0.0, true);
  EXPECT_LT(clean, 0.2);
  EXPECT_LT(clean_rotation, 0.06);
  EXPECT_GT(plain, 1.0) << "the outlier should wreck a plain least-squares solve";
  EXPECT_LT(robust, 0.25 * plain) << "robust " << robust << " plain " << plain;
  EXPECT_LT(robust, clean + 0.1) << "robust " << robust << " clean " << clean;
  EXPECT_LT(robust_rotation, clean_rotation + 0.02);
}

TEST(PoseGraph3d, RobustLocalConstraintsAlsoDownWeightAWrongOdometryStep) {
  const auto solve = [](bool robust_local) {
    PoseGraph3dOptions options;
    options.robust_local_constraints = robust_local;
    PoseGraph3d graph(options);
    const Rigid3d step({1.0, 0.0, 0.0}, small_rotation(0.0, 0.0, 0.1));
    Rigid3d pose;
    for (std::size_t i = 0; i < 4; ++i) {
      graph.add_node(PoseGraphNodeKind3d::kScan, pose);
      pose = pose * step;
    }
    const Matrix6d information = diagonal_information(100.0, 100.0);
    // Two agreeing local matches 0 -> 2, one wild odometry step 1 -> 2 and a consistent 0 -> 1.
    graph.add_constraint({0, 1, step, information, PoseGraphConstraintKind3d::kOdometry});
    graph.add_constraint({0, 2, step * step, information, PoseGraphConstraintKind3d::kLocalMatch});
    graph.add_constraint({0, 2, step * step, information, PoseGraphConstraintKind3d::kLocalMatch});
    graph.add_constraint({1, 2, Rigid3d({5.0, 3.0, 2.0}, Eigen::Quaterniond::Identity()), information,
                          PoseGraphConstraintKind3d::kOdometry});
    EXPECT_TRUE(graph.optimize().ok());
    return (graph.pose(2).translation() - (step * step).translation()).norm();
  };
  const double plain = solve(false);
  const double robust = solve(true);
  EXPECT_GT(plain, 0.5);
  EXPECT_LT(robust, 0.2 * plain) << "robust " << robust << " plain " << plain;
}

TEST(PoseGraph3d, RejectsBadOptionsIdsAndInformation) {
  PoseGraph3dOptions bad;
  bad.huber_scale = -1.0;
  EXPECT_THROW(PoseGraph3d{bad}, std::invalid_argument);
  bad = {};
  bad.max_iterations = 0;
  EXPECT_THROW(PoseGraph3d{bad}, std::invalid_argument);
  bad = {};
  bad.num_threads = 0;
  EXPECT_THROW(PoseGraph3d{bad}, std::invalid_argument);

  PoseGraph3d graph({});
  graph.add_node(PoseGraphNodeKind3d::kSubmap, Rigid3d());
  graph.add_node(PoseGraphNodeKind3d::kScan, Rigid3d({1.0, 0.0, 0.0}, Eigen::Quaterniond::Identity()));
  const auto constraint = [](std::size_t from, std::size_t to, const Matrix6d& information) {
    return PoseGraphConstraint3d{from, to, Rigid3d(), information, PoseGraphConstraintKind3d::kOdometry};
  };
  EXPECT_THROW(graph.add_constraint(constraint(0, 2, Matrix6d::Identity())), std::out_of_range);
  EXPECT_THROW(graph.add_constraint(constraint(1, 1, Matrix6d::Identity())), std::invalid_argument);
  EXPECT_THROW(graph.add_constraint(constraint(0, 1, -Matrix6d::Identity())), std::invalid_argument);
  Matrix6d asymmetric = Matrix6d::Identity();
  asymmetric(0, 5) = 0.5;
  EXPECT_THROW(graph.add_constraint(constraint(0, 1, asymmetric)), std::invalid_argument);
  Matrix6d not_finite = Matrix6d::Identity();
  not_finite(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(graph.add_constraint(constraint(0, 1, not_finite)), std::invalid_argument);
  PoseGraphConstraint3d nan_measurement = constraint(0, 1, Matrix6d::Identity());
  nan_measurement.T_from_to = Rigid3d({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}, Eigen::Quaterniond::Identity());
  EXPECT_THROW(graph.add_constraint(nan_measurement), std::invalid_argument);
  EXPECT_THROW(graph.set_fixed(5), std::out_of_range);
  EXPECT_THROW(static_cast<void>(graph.is_fixed(2)), std::out_of_range);
  EXPECT_THROW(static_cast<void>(graph.pose(2)), std::out_of_range);
  EXPECT_THROW(graph.set_pose(2, Rigid3d()), std::out_of_range);
  EXPECT_THROW(static_cast<void>(graph.kind(7)), std::out_of_range);
  EXPECT_EQ(graph.constraint_count(), 0u);
  EXPECT_EQ(graph.node_count(), 2u);
  EXPECT_EQ(graph.kind(0), PoseGraphNodeKind3d::kSubmap);
  EXPECT_TRUE(graph.is_fixed(0));
  EXPECT_FALSE(graph.is_fixed(1));
}

TEST(PoseGraph3d, FixedNodesStayAndFreeNodesFollowTheConstraints) {
  PoseGraph3d graph({});
  const Rigid3d origin = Rigid3d::from_translation_rpy({0.5, -0.5, 1.0}, 0.2, 0.1, -0.4);
  const Rigid3d unconstrained = Rigid3d::from_translation_rpy({5.0, 5.0, 5.0}, 0.0, 0.3, 1.0);
  graph.add_node(PoseGraphNodeKind3d::kSubmap, origin);
  graph.add_node(PoseGraphNodeKind3d::kScan, origin);
  graph.add_node(PoseGraphNodeKind3d::kScan, unconstrained);
  const Rigid3d measured = Rigid3d::from_translation_rpy({2.0, 1.0, -0.5}, 0.3, -0.2, 0.5);
  graph.add_constraint({0, 1, measured, Matrix6d::Identity(), PoseGraphConstraintKind3d::kLocalMatch});
  const auto s = graph.optimize();
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->converged);
  const Rigid3d expected = origin * measured;
  EXPECT_LT((graph.pose(1).translation() - expected.translation()).norm(), 1e-6);
  EXPECT_LT(rotation_angle_between(graph.pose(1).rotation(), expected.rotation()), 1e-6);
  EXPECT_EQ(graph.pose(0).translation(), origin.translation());
  EXPECT_EQ(graph.pose(2).translation(), unconstrained.translation());
  EXPECT_EQ(graph.poses().size(), 3u);
  // Fix node 1 instead of 0: node 0 moves to satisfy the constraint.
  graph.set_fixed(0, false);
  graph.set_fixed(1);
  const Rigid3d moved = Rigid3d::from_translation_rpy({3.0, 1.0, 0.0}, 0.0, 0.0, 0.5);
  graph.set_pose(1, moved);
  ASSERT_TRUE(graph.optimize().ok());
  const Rigid3d expected_origin = moved * measured.inverse();
  EXPECT_LT((graph.pose(0).translation() - expected_origin.translation()).norm(), 1e-6);
  EXPECT_LT(rotation_angle_between(graph.pose(0).rotation(), expected_origin.rotation()), 1e-6);
  EXPECT_EQ(graph.pose(1).translation(), moved.translation());
}

TEST(PoseGraph3d, AGraphWithoutConstraintsIsTriviallyConverged) {
  PoseGraph3d graph({});
  graph.add_node(PoseGraphNodeKind3d::kScan, Rigid3d());
  const auto s = graph.optimize();
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->converged);
  EXPECT_EQ(s->iterations, 0);
}

}  // namespace
}  // namespace cairn::mapping
