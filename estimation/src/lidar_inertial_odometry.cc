#include "cairn/estimation/lidar_inertial_odometry.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

#include <ceres/ceres.h>

#include "cairn/estimation/so3.h"
#include "cairn/mapping/probability3d/probability_differentiable_sample.h"
#include "cairn/mapping/tsdf3d/tsdf_differentiable_sample.h"

namespace cairn::estimation {
namespace {

Pose3<double> to_pose(const Rigid3d& T) { return {T.translation(), T.rotation().normalized()}; }
Rigid3d to_rigid(const Pose3<double>& p) { return {p.translation, p.rotation.normalized()}; }

// Parameter storage of one control point: translation (3), quaternion x y z w (Eigen's layout).
struct PoseParameters {
  double translation[3];
  double rotation[4];

  static PoseParameters from(const Pose3<double>& p) {
    PoseParameters out{};
    for (int i = 0; i < 3; ++i) out.translation[i] = p.translation[i];
    out.rotation[0] = p.rotation.x();
    out.rotation[1] = p.rotation.y();
    out.rotation[2] = p.rotation.z();
    out.rotation[3] = p.rotation.w();
    return out;
  }
  Pose3<double> pose() const {
    return {Eigen::Vector3d(translation[0], translation[1], translation[2]),
            Eigen::Quaterniond(rotation[3], rotation[0], rotation[1], rotation[2]).normalized()};
  }
};

template <typename T>
Pose3<T> pose_from(const T* translation, const T* rotation) {
  Pose3<T> p;
  p.translation = Eigen::Matrix<T, 3, 1>(translation[0], translation[1], translation[2]);
  p.rotation = Eigen::Quaternion<T>(rotation[3], rotation[0], rotation[1], rotation[2]);
  return p;
}

// A point's residuals in the submap: its TSDF value (0 where no level is valid) ...
struct TsdfResidual {
  static constexpr int kResiduals = 1;
  const mapping::MultiResolutionTsdf3d* map;
  template <typename T>
  void operator()(const Eigen::Matrix<T, 3, 1>& in_submap, T* residual) const {
    if (!mapping::sample_tsdf(*map, in_submap, residual[0])) residual[0] = T(0.0);
  }
};

// ... or the probability ablation's (1 - P) on the two finest levels, each times its voxel size.
struct ProbabilityResidual {
  static constexpr int kResiduals = 2;
  std::span<const mapping::ProbabilityGrid3d> grids;
  template <typename T>
  void operator()(const Eigen::Matrix<T, 3, 1>& in_submap, T* residual) const {
    for (int level = 0; level < kResiduals; ++level) {
      if (static_cast<std::size_t>(level) >= grids.size()) {
        residual[level] = T(0.0);
        continue;
      }
      const mapping::ProbabilityGrid3d& grid = grids[static_cast<std::size_t>(level)];
      residual[level] = T(grid.resolution_m()) * (T(1.0) - mapping::sample_probability(grid, in_submap));
    }
  }
};

// The residuals of a point placed at its own time between control points a and b, in the submap.
template <typename Residual>
struct ContinuousPointCost {
  Residual map;
  Eigen::Vector3d point_in_base;
  double alpha;
  Eigen::Quaterniond q_submap_local;
  Eigen::Vector3d t_submap_local;

  template <typename T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, T* residual) const {
    const Pose3<T> pose = interpolate(T(alpha), pose_from(ta, qa), pose_from(tb, qb));
    const Eigen::Matrix<T, 3, 1> local = pose * point_in_base.cast<T>();
    const Eigen::Matrix<T, 3, 1> in_submap = q_submap_local.cast<T>() * local + t_submap_local.cast<T>();
    map(in_submap, residual);
    return true;
  }
};

// The residuals of a de-skewed point moved rigidly by one pose (discrete ablation).
template <typename Residual>
struct RigidPointCost {
  Residual map;
  Eigen::Vector3d point_in_end_frame;
  Eigen::Quaterniond q_submap_local;
  Eigen::Vector3d t_submap_local;

  template <typename T>
  bool operator()(const T* t, const T* q, T* residual) const {
    const Eigen::Matrix<T, 3, 1> local = pose_from(t, q) * point_in_end_frame.cast<T>();
    const Eigen::Matrix<T, 3, 1> in_submap = q_submap_local.cast<T>() * local + t_submap_local.cast<T>();
    map(in_submap, residual);
    return true;
  }
};

template <typename Residual>
ceres::CostFunction* continuous_point_cost(const Residual& r, const Eigen::Vector3d& point, double alpha,
                                           const Eigen::Quaterniond& q_sl, const Eigen::Vector3d& t_sl) {
  return new ceres::AutoDiffCostFunction<ContinuousPointCost<Residual>, Residual::kResiduals, 3, 4, 3, 4>(
      new ContinuousPointCost<Residual>{r, point, alpha, q_sl, t_sl});
}

template <typename Residual>
ceres::CostFunction* rigid_point_cost(const Residual& r, const Eigen::Vector3d& point, const Eigen::Quaterniond& q_sl,
                                      const Eigen::Vector3d& t_sl) {
  return new ceres::AutoDiffCostFunction<RigidPointCost<Residual>, Residual::kResiduals, 3, 4>(
      new RigidPointCost<Residual>{r, point, q_sl, t_sl});
}

// Eq. 5.12's odometry term: r = [p, Log R] of T_b^-1 T_a dT, weighted.
struct RelativePoseCost {
  Eigen::Vector3d delta_translation;
  Eigen::Quaterniond delta_rotation;
  double translation_weight;
  double rotation_weight;

  template <typename T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, T* residual) const {
    const Pose3<T> a = pose_from(ta, qa);
    const Pose3<T> b = pose_from(tb, qb);
    const Eigen::Quaternion<T> qb_inv = b.rotation.conjugate();
    const Eigen::Quaternion<T> q_ba = qb_inv * a.rotation;
    const Eigen::Matrix<T, 3, 1> t_ba = qb_inv * (a.translation - b.translation);
    const Eigen::Quaternion<T> q_error = q_ba * delta_rotation.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_error = q_ba * delta_translation.cast<T>() + t_ba;
    const Eigen::Matrix<T, 3, 1> r_error = so3::log_quaternion(q_error);
    for (int i = 0; i < 3; ++i) {
      residual[i] = T(translation_weight) * t_error[i];
      residual[3 + i] = T(rotation_weight) * r_error[i];
    }
    return true;
  }
};

// The gravity term: the base frame's up direction against the odometry's (yaw unobserved).
struct GravityCost {
  Eigen::Vector3d up_in_local;
  Eigen::Vector3d up_in_base;  // R_odom_base^T e_z
  double weight;

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    const Eigen::Quaternion<T> rotation(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> up = rotation.conjugate() * up_in_local.cast<T>();
    for (int i = 0; i < 3; ++i) residual[i] = T(weight) * (up[i] - T(up_in_base[i]));
    return true;
  }
};

// Gravity's up direction seen from the base frame of a gravity-aligned pose.
Eigen::Vector3d up_in_base(const Rigid3d& T_frame_base) {
  return T_frame_base.rotation().conjugate() * Eigen::Vector3d::UnitZ();
}

std::uint64_t voxel_key(const Eigen::Vector3f& p, double voxel_m) {
  const auto axis = [&](float v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / voxel_m)) & 0x1FFFFF);
  };
  return (axis(p.x()) << 42U) | (axis(p.y()) << 21U) | axis(p.z());
}

// Indices of the points kept by a first-come voxel filter and the range gate.
std::vector<std::size_t> filter_points(std::span<const Eigen::Vector3f> points, const Eigen::Vector3d& origin,
                                       double min_range_m, double voxel_m) {
  std::vector<std::size_t> kept;
  kept.reserve(points.size());
  std::unordered_set<std::uint64_t> occupied;
  if (voxel_m > 0.0) occupied.reserve(points.size());
  const Eigen::Vector3f o = origin.cast<float>();
  const float min_range_sq = static_cast<float>(min_range_m * min_range_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite() || (p - o).squaredNorm() < min_range_sq) continue;
    if (voxel_m > 0.0 && !occupied.insert(voxel_key(p, voxel_m)).second) continue;
    kept.push_back(i);
  }
  return kept;
}

}  // namespace

LidarInertialOdometry::LidarInertialOdometry(const LidarInertialOdometryOptions& options, OdometryPoseFunction odometry)
    : options_(options), odometry_(std::move(odometry)) {
  if (options.control_points_per_sweep < 1 || !(options.odometry_translation_weight >= 0.0) ||
      !(options.odometry_rotation_weight >= 0.0) || !(options.gravity_weight >= 0.0) ||
      !(options.huber_scale_m >= 0.0) || options.max_iterations < 1 ||
      !(options.registration_voxel_m >= 0.0) || options.max_registration_points == 0 ||
      !(options.insertion_voxel_m >= 0.0) || !(options.min_range_m >= 0.0) || !(options.min_valid_fraction >= 0.0) ||
      options.num_threads < 1) {
    throw std::invalid_argument(
        "LidarInertialOdometry: control_points_per_sweep, max_iterations, max_registration_points and "
        "num_threads must be >= 1; weights, voxel sizes, ranges and fractions >= 0");
  }
  mapping::Submap3dOptions submaps = options.submaps;
  submaps.probability_grids = submaps.probability_grids || options.probability_matching;
  submaps_ = std::make_unique<mapping::ActiveSubmaps3d>(submaps);
}

LidarInertialOdometry::~LidarInertialOdometry() = default;

std::optional<Rigid3d> LidarInertialOdometry::pose_at(Time time) const {
  const auto p = trajectory_.pose_at(time);
  if (!p) return std::nullopt;
  if (odometry_ && options_.odometry_shaped_output) {
    if (const auto shaped = odometry_shaped_pose_at(time)) return shaped;
  }
  return to_rigid(*p);
}

// Between control points the odometry's own motion, anchored at both ends: from control point a the
// odometry's increment to `time`, times the share (by time) of the correction that closes the segment
// at control point b. Within a segment it keeps the IMU-rate motion (ramp edges, turns on the spot)
// that straight interpolation between control points a second apart would cut off.
std::optional<Rigid3d> LidarInertialOdometry::odometry_shaped_pose_at(Time time) const {
  const std::optional<std::size_t> i = trajectory_.segment_index(time);
  const auto& points = trajectory_.control_points();
  if (!i || *i + 1 >= points.size()) return std::nullopt;
  const auto& a = points[*i];
  const auto& b = points[*i + 1];
  const auto odometry_a = odometry_(a.time);
  const auto odometry_b = odometry_(b.time);
  const auto odometry_t = odometry_(time);
  if (!odometry_a || !odometry_b || !odometry_t) return std::nullopt;
  const Rigid3d T_a = to_rigid(a.pose);
  const Rigid3d T_b = to_rigid(b.pose);
  const Rigid3d predicted_b = T_a * (odometry_a->inverse() * *odometry_b);
  const Rigid3d correction = predicted_b.inverse() * T_b;  // in b's predicted frame
  const double alpha = static_cast<double>((time - a.time).ns()) / static_cast<double>((b.time - a.time).ns());
  const Eigen::Vector3d rotation_vector = so3::log_quaternion(correction.rotation());
  const Rigid3d partial(alpha * correction.translation(), so3::exp_quaternion(Eigen::Vector3d(alpha * rotation_vector)));
  return T_a * (odometry_a->inverse() * *odometry_t) * partial;
}

std::vector<std::shared_ptr<const mapping::Submap3d>> LidarInertialOdometry::take_finished_submaps() {
  return std::exchange(finished_, {});
}

Rigid3d LidarInertialOdometry::predict(Time time) const {
  if (trajectory_.empty()) {
    if (odometry_) {
      if (const auto T = odometry_(time)) return *T;
    }
    return Rigid3d::identity();
  }
  const auto& points = trajectory_.control_points();
  const Rigid3d last = to_rigid(points.back().pose);
  if (odometry_) {
    const auto at_last = odometry_(points.back().time);
    const auto at_time = odometry_(time);
    if (at_last && at_time) return last * (at_last->inverse() * *at_time);
  }
  if (points.size() < 2) return last;
  // Constant velocity from the last segment.
  const Rigid3d previous = to_rigid(points[points.size() - 2].pose);
  const double dt = static_cast<double>((points.back().time - points[points.size() - 2].time).ns());
  const double scale = static_cast<double>((time - points.back().time).ns()) / dt;
  const Rigid3d step = previous.inverse() * last;
  const Eigen::Vector3d rotation_vector = so3::log_quaternion(step.rotation());
  return last * Rigid3d(scale * step.translation(), so3::exp_quaternion(Eigen::Vector3d(scale * rotation_vector)));
}

Result<LidarOdometryResult> LidarInertialOdometry::add_sweep(const LidarSweepInput& sweep) {
  if (sweep.points_in_base.empty()) return Error{"lidar odometry: empty sweep"};
  if (sweep.time_offsets_ns.size() != sweep.points_in_base.size()) {
    return Error{"lidar odometry: one time offset per point needed"};
  }
  if (!sweep.normals_in_base.empty() && sweep.normals_in_base.size() != sweep.points_in_base.size()) {
    return Error{"lidar odometry: normals must be empty or one per point"};
  }
  if (!(sweep.end_time > sweep.start_time)) return Error{"lidar odometry: sweep end_time must be after start_time"};
  if (!trajectory_.empty() && sweep.end_time <= trajectory_.end_time()) {
    return Error{"lidar odometry: sweep ends before the previous one ended"};
  }
  const auto started = std::chrono::steady_clock::now();
  // A point's time, clamped into the sweep (a caller's end_time may precede the last point slightly).
  const auto point_time = [&](std::size_t i) {
    return std::min(sweep.start_time + Duration::nanoseconds(sweep.time_offsets_ns[i]), sweep.end_time);
  };
  LidarOdometryResult result;
  result.time = sweep.end_time;

  // Control points: the fixed first one (previous sweep's last), then the free ones, predicted.
  // Points before this time are not used: the first sweep may start before the odometry has a pose.
  Time first_usable = Time::min();
  if (trajectory_.empty()) {
    Time start = sweep.start_time;
    std::optional<Rigid3d> seeded = odometry_ ? odometry_(start) : std::nullopt;
    if (odometry_ && !seeded) {
      // The odometry was initialised during the sweep (a pose at some time means poses after it): start
      // the trajectory where it begins, to 1 ms. Anchoring the start at an unknown pose instead would
      // smear this sweep's points over the motion made before.
      if (!odometry_(sweep.end_time)) return Error{"lidar odometry: the odometry has no pose within the first sweep yet"};
      Time no_pose = start;
      Time pose = sweep.end_time;
      while ((pose - no_pose).ns() > 1'000'000) {
        const Time middle = no_pose + Duration::nanoseconds((pose - no_pose).ns() / 2);
        (odometry_(middle) ? pose : no_pose) = middle;
      }
      start = pose;
      seeded = odometry_(start);
      first_usable = start;
    }
    if (seeded) up_in_local_ = Eigen::Vector3d::UnitZ();
    (void)trajectory_.add(start, to_pose(seeded.value_or(predict(start))));
  } else if (!up_in_local_ && odometry_ && options_.gravity_weight > 0.0) {
    if (const std::optional<Rigid3d> T_odom_base = odometry_(trajectory_.end_time())) {
      const Rigid3d T_local_base = to_rigid(trajectory_.control_points().back().pose);
      up_in_local_ = T_local_base.rotation() * up_in_base(*T_odom_base);
    }
  }
  const std::size_t fixed_index = trajectory_.size() - 1;
  const Time t0 = trajectory_.end_time();
  const int free_count = options_.continuous_time ? options_.control_points_per_sweep : 4;
  std::vector<std::pair<Time, Rigid3d>> predicted;
  for (int k = 1; k <= free_count; ++k) {
    const Time t = k == free_count ? sweep.end_time
                                   : t0 + Duration::nanoseconds((sweep.end_time - t0).ns() * k / free_count);
    predicted.emplace_back(t, predict(t));
  }
  for (const auto& [t, T] : predicted) (void)trajectory_.add(t, to_pose(T));

  const auto matching = submaps_->matching_submap();
  if (matching) {
    const Rigid3d T_submap_local = matching->T_local_submap().inverse();
    const mapping::MultiResolutionTsdf3d& map = matching->map();
    std::vector<std::size_t> selected =
        filter_points(sweep.points_in_base, sweep.sensor_origin_in_base, options_.min_range_m, options_.registration_voxel_m);
    if (selected.size() > options_.max_registration_points) {
      std::vector<std::size_t> thinned;
      const double stride = static_cast<double>(selected.size()) / static_cast<double>(options_.max_registration_points);
      for (std::size_t k = 0; k < options_.max_registration_points; ++k) {
        thinned.push_back(selected[static_cast<std::size_t>(static_cast<double>(k) * stride)]);
      }
      selected = std::move(thinned);
    }
    // Only points after the fixed control point move with the free ones.
    std::vector<std::size_t> usable;
    for (std::size_t i : selected) {
      if (point_time(i) >= t0) usable.push_back(i);
    }
    result.registration_points = usable.size();
    for (std::size_t i : usable) {
      const auto pose = trajectory_.pose_at(point_time(i));
      if (pose && map.interpolate(T_submap_local * (to_rigid(*pose) * Eigen::Vector3d(sweep.points_in_base[i].cast<double>())))) {
        ++result.valid_points;
      }
    }
    const bool enough = result.valid_points > 0 && static_cast<double>(result.valid_points) >=
                                                       options_.min_valid_fraction * static_cast<double>(usable.size());
    if (enough) {
      auto& control = trajectory_.mutable_control_points();
      ceres::Problem::Options problem_options;
      problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
      problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
      problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(problem_options);
      ceres::EigenQuaternionManifold quaternion_manifold;
      auto loss = [&]() -> ceres::LossFunction* {
        return options_.huber_scale_m > 0.0 ? new ceres::HuberLoss(options_.huber_scale_m) : nullptr;
      };
      // The gravity term on a free control point at time t (see the contract at the top).
      const auto add_gravity = [&](Time t, PoseParameters& p) {
        if (!(options_.gravity_weight > 0.0) || !up_in_local_) return;
        const std::optional<Rigid3d> T_odom_base = odometry_(t);
        if (!T_odom_base) return;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GravityCost, 3, 4>(
                                     new GravityCost{*up_in_local_, up_in_base(*T_odom_base), options_.gravity_weight}),
                                 nullptr, p.rotation);
      };
      const Eigen::Quaterniond q_sl = T_submap_local.rotation();
      const Eigen::Vector3d t_sl = T_submap_local.translation();
      std::vector<PoseParameters> parameters;
      if (options_.continuous_time) {
        parameters.reserve(control.size() - fixed_index);
        for (std::size_t j = fixed_index; j < control.size(); ++j) parameters.push_back(PoseParameters::from(control[j].pose));
        for (std::size_t i : usable) {
          const Time t = point_time(i);
          std::size_t segment = trajectory_.segment_index(t).value_or(control.size() - 2);
          if (segment + 1 >= control.size()) segment = control.size() - 2;
          const double alpha = static_cast<double>((t - control[segment].time).ns()) /
                               static_cast<double>((control[segment + 1].time - control[segment].time).ns());
          PoseParameters& a = parameters[segment - fixed_index];
          PoseParameters& b = parameters[segment + 1 - fixed_index];
          const Eigen::Vector3d point = sweep.points_in_base[i].cast<double>();
          ceres::CostFunction* cost =
              options_.probability_matching
                  ? continuous_point_cost(ProbabilityResidual{matching->probability_grids()}, point, alpha, q_sl, t_sl)
                  : continuous_point_cost(TsdfResidual{&map}, point, alpha, q_sl, t_sl);
          problem.AddResidualBlock(cost, loss(), a.translation, a.rotation, b.translation, b.rotation);
        }
        for (std::size_t j = 0; j + 1 < parameters.size(); ++j) {
          // Predicted relative motion = odometry's (or the constant-velocity model's).
          const Rigid3d delta = to_rigid(control[fixed_index + j].pose).inverse() * to_rigid(control[fixed_index + j + 1].pose);
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 3, 4, 3, 4>(new RelativePoseCost{
                                       delta.translation(), delta.rotation(), options_.odometry_translation_weight,
                                       options_.odometry_rotation_weight}),
                                   nullptr, parameters[j].translation, parameters[j].rotation, parameters[j + 1].translation,
                                   parameters[j + 1].rotation);
        }
        for (std::size_t j = 1; j < parameters.size(); ++j) add_gravity(control[fixed_index + j].time, parameters[j]);
        for (PoseParameters& p : parameters) {
          if (problem.HasParameterBlock(p.rotation)) problem.SetManifold(p.rotation, &quaternion_manifold);
        }
        problem.SetParameterBlockConstant(parameters[0].translation);
        problem.SetParameterBlockConstant(parameters[0].rotation);
      } else {
        // Discrete: de-skew with the prediction into the end frame, then one rigid pose.
        const Rigid3d predicted_end = to_rigid(control.back().pose);
        const Rigid3d end_inverse = predicted_end.inverse();
        parameters.push_back(PoseParameters::from(control[fixed_index].pose));
        parameters.push_back(PoseParameters::from(control.back().pose));
        for (std::size_t i : usable) {
          const auto pose = trajectory_.pose_at(point_time(i));
          if (!pose) continue;
          const Rigid3d at = to_rigid(*pose);
          const Eigen::Vector3d deskewed = end_inverse * (at * Eigen::Vector3d(sweep.points_in_base[i].cast<double>()));
          ceres::CostFunction* cost =
              options_.probability_matching
                  ? rigid_point_cost(ProbabilityResidual{matching->probability_grids()}, deskewed, q_sl, t_sl)
                  : rigid_point_cost(TsdfResidual{&map}, deskewed, q_sl, t_sl);
          problem.AddResidualBlock(cost, loss(), parameters[1].translation, parameters[1].rotation);
        }
        const Rigid3d delta = to_rigid(control[fixed_index].pose).inverse() * predicted_end;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 3, 4, 3, 4>(new RelativePoseCost{
                                     delta.translation(), delta.rotation(), options_.odometry_translation_weight,
                                     options_.odometry_rotation_weight}),
                                 nullptr, parameters[0].translation, parameters[0].rotation, parameters[1].translation,
                                 parameters[1].rotation);
        add_gravity(control.back().time, parameters[1]);
        problem.SetManifold(parameters[1].rotation, &quaternion_manifold);
        problem.SetParameterBlockConstant(parameters[0].translation);
        problem.SetParameterBlockConstant(parameters[0].rotation);
      }
      ceres::Solver::Options solver_options;
      solver_options.linear_solver_type = ceres::DENSE_QR;
      solver_options.max_num_iterations = options_.max_iterations;
      solver_options.num_threads = options_.num_threads;
      solver_options.logging_type = ceres::SILENT;
      solver_options.minimizer_progress_to_stdout = false;
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      result.iterations = static_cast<int>(summary.iterations.size());
      result.initial_cost = summary.initial_cost;
      result.final_cost = summary.final_cost;
      result.registered = summary.IsSolutionUsable();
      if (result.registered) {
        if (options_.continuous_time) {
          for (std::size_t j = 1; j < parameters.size(); ++j) control[fixed_index + j].pose = parameters[j].pose();
        } else {
          // Every predicted control point of this sweep moves with the end pose's correction.
          const Rigid3d correction = to_rigid(parameters[1].pose()) * to_rigid(control.back().pose).inverse();
          for (std::size_t j = fixed_index + 1; j < control.size(); ++j) {
            control[j].pose = to_pose(correction * to_rigid(control[j].pose));
          }
        }
      }
    }
  }

  // Insert the motion-compensated sweep.
  const std::vector<std::size_t> inserted =
      filter_points(sweep.points_in_base, sweep.sensor_origin_in_base, options_.min_range_m, options_.insertion_voxel_m);
  ends_.clear();
  origins_.clear();
  normals_.clear();
  for (std::size_t i : inserted) {
    if (point_time(i) < first_usable) continue;
    const auto pose = trajectory_.pose_at(std::max(point_time(i), trajectory_.start_time()));
    if (!pose) continue;
    const Rigid3d T = to_rigid(*pose);
    ends_.push_back(T * Eigen::Vector3d(sweep.points_in_base[i].cast<double>()));
    origins_.push_back(T * sweep.sensor_origin_in_base);
    if (!sweep.normals_in_base.empty()) normals_.push_back(T.rotation() * sweep.normals_in_base[i]);
  }
  result.inserted_points = ends_.size();
  const Rigid3d T_end = to_rigid(trajectory_.control_points().back().pose);
  const mapping::InsertionResult3d insertion = submaps_->insert(ends_, origins_, normals_, T_end);
  result.submaps_finished = insertion.finished.size();
  result.inserted_into.assign(insertion.inserted_into.begin(), insertion.inserted_into.end());
  for (const auto& f : insertion.finished) finished_.push_back(f);
  result.T_local_base = T_end;
  // Keep only what the next sweep needs (its fixed first control point and this sweep).
  trajectory_.trim_before(sweep.start_time);
  result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace cairn::estimation
