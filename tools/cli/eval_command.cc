// cairn eval: trajectory metrics (Kümmerle relations, ATE, RPE), map accuracy against a world mesh,
// trajectory figures, and benchmark helpers (relations from a reference, reference / odometry
// trajectories of a CARMEN log, odometry degradation).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/drivers/carmen/carmen_log_reader.h"
#include "cairn/mapping/evaluation/absolute_trajectory_error.h"
#include "cairn/mapping/evaluation/map_accuracy.h"
#include "cairn/mapping/evaluation/odometry_degradation.h"
#include "cairn/mapping/evaluation/pose_relations.h"
#include "cairn/mapping/evaluation/relative_displacement_error.h"
#include "cairn/mapping/evaluation/relative_pose_error.h"
#include "cairn/mapping/evaluation/triangle_mesh.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/point_cloud_ply.h"
#include "commands.h"
#include "eval_plot.h"

namespace cairn::cli {
namespace {

using mapping::ErrorStatistics;

template <typename T>
T or_fail(Result<T> r, const char* what) {
  if (!r) throw std::runtime_error(std::string(what) + ": " + r.error().message);
  return std::move(*r);
}

nlohmann::json to_json(const ErrorStatistics& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::json to_json(const mapping::MeanStd& s) { return {{"mean", s.mean}, {"std", s.stddev}}; }

const char* association_name(mapping::TrajectoryAssociation a) {
  switch (a) {
    case mapping::TrajectoryAssociation::kByIndex: return "index";
    case mapping::TrajectoryAssociation::kByStamp: return "stamp";
    case mapping::TrajectoryAssociation::kAutomatic: return "auto";
  }
  return "?";
}

struct AssociationArguments {
  std::string mode = "auto";
  double tolerance_s = 0.02;
  mapping::AssociationOptions options() const {
    mapping::AssociationOptions o;
    o.mode = mode == "index"   ? mapping::TrajectoryAssociation::kByIndex
             : mode == "stamp" ? mapping::TrajectoryAssociation::kByStamp
                               : mapping::TrajectoryAssociation::kAutomatic;
    o.stamp_tolerance = Duration::seconds(tolerance_s);
    return o;
  }
};

void add_association_options(CLI::App* cmd, AssociationArguments& a) {
  cmd->add_option("--associate", a.mode, "Pose association: auto (index when sizes match), index, stamp")
      ->check(CLI::IsMember({"auto", "index", "stamp"}));
  cmd->add_option("--tolerance-s", a.tolerance_s, "Stamp association tolerance")->check(CLI::PositiveNumber);
}

// ---- relations -----------------------------------------------------------------------------------

struct RelationsArguments {
  std::string trajectory;
  std::string relations;
  double tolerance_s = 0.001;
  bool skip_unmatched = false;
  bool json = false;
};

int run_relations(const RelationsArguments& a) {
  const mapping::Trajectory2d estimate =
      mapping::to_trajectory_2d(or_fail(mapping::read_tum_trajectory_file(a.trajectory), "trajectory"));
  const std::vector<mapping::PoseRelation2d> relations =
      or_fail(mapping::read_pose_relations_file(a.relations), "relations");
  mapping::RelationEvaluationOptions o;
  o.stamp_tolerance = Duration::seconds(a.tolerance_s);
  o.skip_unmatched = a.skip_unmatched;
  const mapping::RelationEvaluation e = or_fail(mapping::evaluate_relations(estimate, relations, o), "relations");
  const mapping::RelativeDisplacementStats& s = e.stats;
  if (a.json) {
    nlohmann::json j{{"relations", s.relations},
                     {"unmatched", e.unmatched},
                     {"translational_abs_m", to_json(s.translational_abs_m)},
                     {"translational_sq_m2", to_json(s.translational_sq_m2)},
                     {"rotational_abs_deg", to_json(s.rotational_abs_deg)},
                     {"rotational_sq_deg2", to_json(s.rotational_sq_deg2)}};
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("relations: {} evaluated, {} unmatched\n", s.relations, e.unmatched);
  fmt::print("  absolute translational  {:.4f} +- {:.4f} m\n", s.translational_abs_m.mean, s.translational_abs_m.stddev);
  fmt::print("  squared translational   {:.4f} +- {:.4f} m^2\n", s.translational_sq_m2.mean, s.translational_sq_m2.stddev);
  fmt::print("  absolute rotational     {:.4f} +- {:.4f} deg\n", s.rotational_abs_deg.mean, s.rotational_abs_deg.stddev);
  fmt::print("  squared rotational      {:.4f} +- {:.4f} deg^2\n", s.rotational_sq_deg2.mean, s.rotational_sq_deg2.stddev);
  return 0;
}

// ---- ate / rpe -----------------------------------------------------------------------------------

struct AteArguments {
  std::string estimate;
  std::string reference;
  std::string align = "se2";
  AssociationArguments association;
  bool json = false;
};

void print_stats(const char* label, const ErrorStatistics& s, const char* unit) {
  fmt::print("  {:<12} rmse {:.4f}  mean {:.4f}  median {:.4f}  p95 {:.4f}  max {:.4f} {}\n", label, s.rmse, s.mean,
             s.median, s.p95, s.max, unit);
}

int run_ate(const AteArguments& a) {
  const mapping::Trajectory3d est = or_fail(mapping::read_tum_trajectory_file(a.estimate), "estimate");
  const mapping::Trajectory3d ref = or_fail(mapping::read_tum_trajectory_file(a.reference), "reference");
  mapping::AbsoluteTrajectoryErrorOptions o;
  o.association = a.association.options();
  o.alignment = a.align == "se3" ? mapping::AlignmentKind::kSe3
                : a.align == "none" ? mapping::AlignmentKind::kNone
                                    : mapping::AlignmentKind::kSe2;
  const mapping::AbsoluteTrajectoryError e = or_fail(mapping::absolute_trajectory_error(est, ref, o), "ate");
  if (a.json) {
    const Eigen::Vector3d& t = e.T_reference_estimate.translation();
    nlohmann::json j{{"poses", e.translation_m.count},
                     {"unmatched", e.unmatched},
                     {"association", association_name(e.association)},
                     {"alignment", a.align},
                     {"alignment_translation_m", {t.x(), t.y(), t.z()}},
                     {"alignment_yaw_deg", mapping::yaw_of(e.T_reference_estimate.rotation()) * 180.0 / 3.14159265358979323846},
                     {"translation_m", to_json(e.translation_m)},
                     {"rotation_deg", to_json(e.rotation_deg)}};
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("ATE over {} poses (association {}, {} unmatched, alignment {})\n", e.translation_m.count,
             association_name(e.association), e.unmatched, a.align);
  print_stats("translation", e.translation_m, "m");
  print_stats("rotation", e.rotation_deg, "deg");
  return 0;
}

struct RpeArguments {
  std::string estimate;
  std::string reference;
  std::size_t delta = 1;
  double window_s = 0.0;
  AssociationArguments association;
  bool json = false;
};

int run_rpe(const RpeArguments& a) {
  const mapping::Trajectory3d est = or_fail(mapping::read_tum_trajectory_file(a.estimate), "estimate");
  const mapping::Trajectory3d ref = or_fail(mapping::read_tum_trajectory_file(a.reference), "reference");
  mapping::RelativePoseErrorOptions o;
  o.association = a.association.options();
  o.delta = a.delta;
  o.window_s = a.window_s;
  const mapping::RelativePoseError e = or_fail(mapping::relative_pose_error(est, ref, o), "rpe");
  if (a.json) {
    nlohmann::json j{{"pairs", e.pairs},
                     {"association", association_name(e.association)},
                     {"delta", a.window_s > 0.0 ? 0 : a.delta},
                     {"window_s", a.window_s},
                     {"translation_m", to_json(e.translation_m)},
                     {"rotation_deg", to_json(e.rotation_deg)}};
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  if (a.window_s > 0.0) {
    fmt::print("RPE over {} pairs {:.3f} s apart (association {})\n", e.pairs, a.window_s, association_name(e.association));
  } else {
    fmt::print("RPE over {} pairs {} poses apart (association {})\n", e.pairs, a.delta, association_name(e.association));
  }
  print_stats("translation", e.translation_m, "m");
  print_stats("rotation", e.rotation_deg, "deg");
  return 0;
}

// ---- map-accuracy --------------------------------------------------------------------------------

struct MapAccuracyArguments {
  std::string map;
  std::string world;
  mapping::MapAccuracyOptions options;
  bool json = false;
  std::string trajectory;    // the map's trajectory (its frame), with
  std::string ground_truth;  // the world-frame ground truth: the map is moved into the world first
  std::string align = "se3";
};

// T_world_map from the map's trajectory and the ground truth: "first" puts the first pose on the ground
// truth at that time (what the robot knows at the start), "se3"/"se2" fit the whole trajectory as ATE does.
Rigid3d map_to_world(const MapAccuracyArguments& a) {
  const mapping::Trajectory3d est = or_fail(mapping::read_tum_trajectory_file(a.trajectory), "trajectory");
  const mapping::Trajectory3d ref = or_fail(mapping::read_tum_trajectory_file(a.ground_truth), "ground truth");
  if (est.empty() || ref.empty()) throw std::runtime_error("map-accuracy: empty trajectory or ground truth");
  if (a.align == "first") {
    const auto nearest = std::min_element(ref.begin(), ref.end(), [&est](const auto& x, const auto& y) {
      return std::abs((x.stamp - est.front().stamp).ns()) < std::abs((y.stamp - est.front().stamp).ns());
    });
    if (std::abs((nearest->stamp - est.front().stamp).to_seconds()) > 0.05) {
      throw std::runtime_error("map-accuracy: no ground-truth pose within 50 ms of the first trajectory pose");
    }
    return nearest->T_world_sensor * est.front().T_world_sensor.inverse();
  }
  mapping::AbsoluteTrajectoryErrorOptions o;
  o.association.mode = mapping::TrajectoryAssociation::kByStamp;
  o.alignment = a.align == "se2" ? mapping::AlignmentKind::kSe2 : mapping::AlignmentKind::kSe3;
  return or_fail(mapping::absolute_trajectory_error(est, ref, o), "alignment").T_reference_estimate;
}

int run_map_accuracy(const MapAccuracyArguments& a) {
  const std::vector<mapping::VoxelPoint> cloud = mapping::read_ply(a.map);
  const Rigid3d T_world_map = a.trajectory.empty() ? Rigid3d() : map_to_world(a);
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.size());
  for (const mapping::VoxelPoint& p : cloud) points.push_back(T_world_map * Eigen::Vector3d(p.position_in_map.cast<double>()));
  const mapping::TriangleMesh mesh = mapping::read_obj(a.world);
  if (mesh.triangles.empty()) throw std::runtime_error("world mesh '" + a.world + "' has no faces");
  const mapping::MapAccuracy m = mapping::evaluate_map_accuracy(points, mesh, a.options);
  const bool bounded = std::isfinite(a.options.max_distance_m);
  if (a.json) {
    nlohmann::json accuracy = to_json(m.distance_m);
    accuracy["what"] = "distance from each map point to the nearest world-mesh triangle";
    nlohmann::json j{{"map_points", m.map_points},
                     {"outliers", m.outliers},
                     {"max_distance_m", bounded ? nlohmann::json(a.options.max_distance_m) : nlohmann::json(nullptr)},
                     {"accuracy_m", accuracy},
                     {"fraction_within_m", {{"0.05", m.fraction_within_5cm}, {"0.10", m.fraction_within_10cm},
                                            {"0.20", m.fraction_within_20cm}}},
                     {"completeness",
                      {{"what", "fraction of area-uniform world-mesh surface samples with a map point within radius_m"},
                       {"fraction", m.completeness},
                       {"radius_m", a.options.completeness_radius_m},
                       {"surface_samples", m.surface_samples},
                       {"seed", a.options.seed}}},
                     {"mesh", {{"vertices", mesh.vertices.size()}, {"triangles", mesh.triangles.size()},
                               {"area_m2", m.mesh_area_m2}}}};
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("map accuracy of {} map points against {} ({} triangles, {:.1f} m^2)\n", m.map_points, a.world,
             mesh.triangles.size(), m.mesh_area_m2);
  fmt::print("accuracy (map point -> nearest mesh triangle, {} points{}):\n", m.distance_m.count,
             bounded ? fmt::format(", {} outliers beyond {} m left out", m.outliers, a.options.max_distance_m) : "");
  print_stats("distance", m.distance_m, "m");
  fmt::print("  within 5 cm {:.1f}%  10 cm {:.1f}%  20 cm {:.1f}% of all map points\n", 100.0 * m.fraction_within_5cm,
             100.0 * m.fraction_within_10cm, 100.0 * m.fraction_within_20cm);
  fmt::print("completeness (mesh surface samples with a map point within {} m): {:.1f}% of {} samples (seed {})\n",
             a.options.completeness_radius_m, 100.0 * m.completeness, m.surface_samples, a.options.seed);
  return 0;
}

// ---- plot ----------------------------------------------------------------------------------------

struct PlotArguments {
  std::string estimate;
  std::string reference;
  std::string output_prefix;
  std::string align = "se2";
  double rpe_window_s = 0.5;
  AssociationArguments association;
};

int run_plot(const PlotArguments& a) {
  const mapping::Trajectory3d est = or_fail(mapping::read_tum_trajectory_file(a.estimate), "estimate");
  const mapping::Trajectory3d ref = or_fail(mapping::read_tum_trajectory_file(a.reference), "reference");
  mapping::AbsoluteTrajectoryErrorOptions o;
  o.association = a.association.options();
  o.alignment = a.align == "se3" ? mapping::AlignmentKind::kSe3
                : a.align == "none" ? mapping::AlignmentKind::kNone
                                    : mapping::AlignmentKind::kSe2;
  const mapping::AbsoluteTrajectoryError e = or_fail(mapping::absolute_trajectory_error(est, ref, o), "ate");
  TrajectoryPlotData data;
  data.title = fmt::format("{} vs {}: ATE rmse {:.3f} m, max {:.3f} m over {} poses (alignment {})",
                           std::filesystem::path(a.estimate).filename().string(),
                           std::filesystem::path(a.reference).filename().string(), e.translation_m.rmse,
                           e.translation_m.max, e.translation_m.count, a.align);
  for (const mapping::StampedPose3d& p : ref) data.reference_xy.push_back(p.T_world_sensor.translation().head<2>());
  const Time start = est[e.pairs.front().first].stamp;
  for (std::size_t k = 0; k < e.pairs.size(); ++k) {
    const Eigen::Vector3d aligned = e.T_reference_estimate * est[e.pairs[k].first].T_world_sensor.translation();
    data.estimate_xy.push_back(aligned.head<2>());
    data.estimate_error_m.push_back(e.translation_errors_m[k]);
    data.ate_over_time_m.push_back({(est[e.pairs[k].first].stamp - start).to_seconds(), e.translation_errors_m[k]});
  }
  std::string rpe_note = "no RPE line";
  if (a.rpe_window_s > 0.0) {
    mapping::RelativePoseErrorOptions r;
    r.association = a.association.options();
    r.window_s = a.rpe_window_s;
    // A trajectory shorter than the window has no RPE pair: the figure then shows the ATE alone.
    if (const Result<mapping::RelativePoseError> rpe = mapping::relative_pose_error(est, ref, r)) {
      for (std::size_t k = 0; k < rpe->translation_errors_m.size(); ++k) {
        data.rpe_over_time_m.push_back(
            {(est[rpe->pair_start_estimates[k]].stamp - start).to_seconds(), rpe->translation_errors_m[k]});
      }
      data.rpe_label = fmt::format("RPE translation over {} s (at window start)", a.rpe_window_s);
      rpe_note = fmt::format("RPE {} s over {} pairs", a.rpe_window_s, rpe->pairs);
    } else {
      rpe_note = "no RPE line: " + rpe.error().message;
    }
  }
  const std::string top = a.output_prefix + "-top.png";
  const std::string error = a.output_prefix + "-error.png";
  write_trajectory_top_view_png(top, data);
  write_error_over_time_png(error, data);
  fmt::print("{} poses (alignment {}, ATE rmse {:.4f} m; {}) plotted to {} and {}\n", e.translation_m.count, a.align,
             e.translation_m.rmse, rpe_note, top, error);
  return 0;
}

// ---- make-relations --------------------------------------------------------------------------------

struct MakeRelationsArguments {
  std::string reference;
  std::size_t step = 1;
  std::string output;
};

int run_make_relations(const MakeRelationsArguments& a) {
  const mapping::Trajectory2d ref =
      mapping::to_trajectory_2d(or_fail(mapping::read_tum_trajectory_file(a.reference), "reference"));
  const std::vector<mapping::PoseRelation2d> relations = mapping::relations_from_trajectory(ref, a.step);
  std::ofstream out(a.output, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write '" + a.output + "'");
  out << "# t1 t2 x y z roll pitch yaw: relations every " << a.step << " poses of " << a.reference << "\n";
  out << mapping::format_pose_relations(relations);
  out.close();
  if (!out) throw std::runtime_error("write to '" + a.output + "' failed");
  fmt::print("{} relations (step {}) written to {}\n", relations.size(), a.step, a.output);
  return 0;
}

// ---- CARMEN helpers --------------------------------------------------------------------------------

drivers::CarmenLog read_log(const std::string& path) {
  return or_fail(drivers::read_carmen_log(path), "log");
}

// Last genuine ODOM before every scan, by file order (identity before the first one).
std::vector<Rigid2d> odometry_at_scans(const drivers::CarmenLog& log, const std::vector<Rigid2d>& odometry) {
  std::vector<Rigid2d> out;
  out.reserve(log.scans.size());
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const std::size_t before = log.odometry_before_scan[i];
    out.push_back(before == 0 ? Rigid2d::identity() : odometry[before - 1]);
  }
  return out;
}

std::vector<Rigid2d> odometry_poses(const drivers::CarmenLog& log) {
  std::vector<Rigid2d> poses;
  poses.reserve(log.odometry.size());
  for (const drivers::CarmenOdometry& o : log.odometry) poses.push_back(o.pose);
  return poses;
}

struct ReferenceArguments {
  std::string log;
  std::string output;
  bool odometry = false;
};

int run_reference(const ReferenceArguments& a) {
  const drivers::CarmenLog log = read_log(a.log);
  mapping::Trajectory2d trajectory;
  const std::vector<Rigid2d> odometry = odometry_at_scans(log, odometry_poses(log));
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    trajectory.push_back({log.scans[i].scan.stamp, a.odometry ? odometry[i] : log.scans[i].laser_pose});
  }
  if (Result<void> w = mapping::write_tum_trajectory_file(a.output, mapping::to_trajectory_3d(trajectory)); !w) {
    throw std::runtime_error(w.error().message);
  }
  fmt::print("{} poses ({}) written to {}\n", trajectory.size(),
             a.odometry ? "odometry at each scan, by file order" : "reference: FLASER laser pose fields", a.output);
  return 0;
}

struct DegradeArguments {
  std::string log;
  std::string output;
  mapping::OdometryDegradationOptions options;
};

std::string format_odom(const drivers::CarmenOdometry& o, const Rigid2d& pose) {
  return fmt::format("ODOM {} {} {} {} {} {} {} {} {}", pose.translation().x(), pose.translation().y(), pose.angle_rad(),
                     o.translational_velocity_mps, o.rotational_velocity_radps, o.acceleration_mps2, o.ipc_timestamp_s,
                     o.host.empty() ? "-" : o.host, o.logger_timestamp_s);
}

std::string format_flaser(const drivers::CarmenLaser& l) {
  std::string line = fmt::format("FLASER {}", l.scan.ranges_m.size());
  for (const float r : l.scan.ranges_m) line += fmt::format(" {}", r);
  line += fmt::format(" {} {} {} {} {} {} {} {} {}", l.laser_pose.translation().x(), l.laser_pose.translation().y(),
                      l.laser_pose.angle_rad(), l.robot_pose.translation().x(), l.robot_pose.translation().y(),
                      l.robot_pose.angle_rad(), l.ipc_timestamp_s, l.host.empty() ? "-" : l.host, l.logger_timestamp_s);
  return line;
}

int run_degrade(const DegradeArguments& a) {
  const drivers::CarmenLog log = read_log(a.log);
  for (const drivers::CarmenLaser& l : log.scans) {
    if (l.format != drivers::CarmenLaserFormat::kFlaser) {
      throw std::runtime_error("degrade-odometry writes FLASER logs only; line " + std::to_string(l.line_number) +
                               " is ROBOTLASER1");
    }
  }
  const std::vector<Rigid2d> degraded = mapping::degrade_odometry(odometry_poses(log), a.options);
  std::vector<std::pair<std::size_t, std::string>> lines;  // (original line number, text)
  for (const drivers::CarmenLaser& l : log.scans) lines.emplace_back(l.line_number, format_flaser(l));
  for (std::size_t i = 0; i < log.odometry.size(); ++i) {
    lines.emplace_back(log.odometry[i].line_number, format_odom(log.odometry[i], degraded[i]));
  }
  // The ODOM line after each laser line repeats the reference pose: kept as it was, so the degraded
  // log still carries the reference and readers still put it aside.
  for (const drivers::CarmenOdometry& o : log.reference_odometry) lines.emplace_back(o.line_number, format_odom(o, o.pose));
  std::sort(lines.begin(), lines.end());
  std::ofstream out(a.output, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write '" + a.output + "'");
  out << fmt::format("# cairn eval degrade-odometry of {}: scale error {}, heading bias {} deg/m, translation noise {}, "
                     "heading noise {} deg/sqrt(m), seed {}\n",
                     std::filesystem::path(a.log).filename().string(), a.options.scale_error,
                     a.options.heading_bias_deg_per_m, a.options.translation_noise_fraction,
                     a.options.heading_noise_deg_per_sqrt_m, a.options.seed);
  for (const auto& [name, value] : log.params) out << "PARAM " << name << " " << value << "\n";
  for (const auto& [number, text] : lines) out << text << "\n";
  out.close();
  if (!out) throw std::runtime_error("write to '" + a.output + "' failed");
  double travelled = 0.0;
  for (std::size_t i = 1; i < log.odometry.size(); ++i) {
    travelled += (log.odometry[i - 1].pose.inverse() * log.odometry[i].pose).translation().norm();
  }
  const Rigid2d end_error = log.odometry.empty() ? Rigid2d() : log.odometry.back().pose.inverse() * degraded.back();
  fmt::print("{} scans, {} odometry poses re-integrated over {:.1f} m; final odometry pose moved by {:.2f} m, {:.1f} deg; "
             "written to {}\n",
             log.scans.size(), log.odometry.size(), travelled, end_error.translation().norm(),
             end_error.angle_rad() * 180.0 / 3.14159265358979323846, a.output);
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, Action& run) {
  auto* eval = app.add_subcommand(
      "eval", "Trajectory metrics (relations, ATE, RPE), map accuracy, trajectory plots and 2D benchmark helpers");
  eval->require_subcommand(1);

  {
    auto* cmd = eval->add_subcommand("relations", "Relative displacement metric of Kümmerle et al. 2009 (TUM trajectory)");
    auto a = std::make_shared<RelationsArguments>();
    cmd->add_option("trajectory", a->trajectory, "Estimated trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("relations", a->relations, "Relations file: t1 t2 x y z roll pitch yaw")->required()->check(CLI::ExistingFile);
    cmd->add_option("--tolerance-s", a->tolerance_s, "Stamp matching tolerance")->check(CLI::PositiveNumber);
    cmd->add_flag("--skip-unmatched", a->skip_unmatched, "Skip relations whose stamps have no pose (counted)");
    cmd->add_flag("--json", a->json, "Print JSON");
    cmd->callback([a, &run] { run = [a] { return run_relations(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("ate", "Absolute trajectory error after rigid alignment (TUM inputs)");
    auto a = std::make_shared<AteArguments>();
    cmd->add_option("estimate", a->estimate, "Estimated trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("reference", a->reference, "Reference trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--align", a->align, "Alignment: se2 (default), se3, none")->check(CLI::IsMember({"se2", "se3", "none"}));
    add_association_options(cmd, a->association);
    cmd->add_flag("--json", a->json, "Print JSON");
    cmd->callback([a, &run] { run = [a] { return run_ate(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("rpe", "Relative pose error over a pose delta or a time window (TUM inputs)");
    auto a = std::make_shared<RpeArguments>();
    cmd->add_option("estimate", a->estimate, "Estimated trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("reference", a->reference, "Reference trajectory (TUM)")->required()->check(CLI::ExistingFile);
    auto* delta = cmd->add_option("--delta", a->delta, "Pair step in associated poses (default 1)")->check(CLI::PositiveNumber);
    cmd->add_option("--window-s", a->window_s, "Pair poses this many seconds apart instead")
        ->check(CLI::PositiveNumber)
        ->excludes(delta);
    add_association_options(cmd, a->association);
    cmd->add_flag("--json", a->json, "Print JSON");
    cmd->callback([a, &run] { run = [a] { return run_rpe(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("map-accuracy",
                                     "Map point cloud (PLY) against the world mesh (OBJ): accuracy and completeness");
    auto a = std::make_shared<MapAccuracyArguments>();
    cmd->add_option("map", a->map, "Map point cloud (cairn PLY, e.g. map.ply)")->required()->check(CLI::ExistingFile);
    cmd->add_option("world", a->world, "World mesh (OBJ with v/f lines, e.g. cairn-sim --world-mesh)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--max-distance", a->options.max_distance_m,
                    "Map points farther from the mesh are outliers, left out of the distance statistics (m)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--completeness-radius", a->options.completeness_radius_m,
                    "A surface sample is covered by a map point this close (m, default 0.10)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--surface-samples", a->options.surface_samples,
                    "Area-uniform mesh samples for completeness (default 200000)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--seed", a->options.seed, "Seed of the surface samples (default 1)");
    auto* traj = cmd->add_option("--trajectory", a->trajectory,
                                 "TUM trajectory in the map's frame (cairnd's trajectory.tum): with --ground-truth, "
                                 "the map is moved into the world frame first")
                     ->check(CLI::ExistingFile);
    auto* gt = cmd->add_option("--ground-truth", a->ground_truth, "World-frame TUM ground truth (cairn-sim)")
                   ->check(CLI::ExistingFile);
    traj->needs(gt);
    gt->needs(traj);
    cmd->add_option("--align", a->align,
                    "first: first pose on the ground truth; se3/se2: fitted over the whole trajectory as ATE")
        ->check(CLI::IsMember({"first", "se3", "se2"}))
        ->capture_default_str();
    cmd->add_flag("--json", a->json, "Print JSON");
    cmd->footer("accuracy: distance from every map point to the nearest mesh triangle (exact);\n"
                "completeness: fraction of the mesh surface (area-uniform samples) with a map point nearby.");
    cmd->callback([a, &run] { run = [a] { return run_map_accuracy(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("plot", "PNG figures of a trajectory against its reference (top view, error over time)");
    auto a = std::make_shared<PlotArguments>();
    cmd->add_option("estimate", a->estimate, "Estimated trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("reference", a->reference, "Reference trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", a->output_prefix, "Prefix of the figures: PREFIX-top.png and PREFIX-error.png")
        ->required();
    cmd->add_option("--alignment,--align", a->align, "Alignment: se2 (default), se3, none")
        ->check(CLI::IsMember({"se2", "se3", "none"}));
    cmd->add_option("--rpe-window-s", a->rpe_window_s, "Window of the RPE line in the error figure (0: none)")
        ->check(CLI::NonNegativeNumber);
    add_association_options(cmd, a->association);
    cmd->callback([a, &run] { run = [a] { return run_plot(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("make-relations", "Relations (i, i + step) from a reference TUM trajectory");
    auto a = std::make_shared<MakeRelationsArguments>();
    cmd->add_option("reference", a->reference, "Reference trajectory (TUM)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--step", a->step, "Pose step (1 = consecutive)")->check(CLI::PositiveNumber);
    cmd->add_option("-o,--output", a->output, "Relations file to write")->required();
    cmd->callback([a, &run] { run = [a] { return run_make_relations(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("reference-trajectory",
                                     "TUM trajectory of a CARMEN log's reference (FLASER pose fields) or odometry");
    auto a = std::make_shared<ReferenceArguments>();
    cmd->add_option("log", a->log, "CARMEN log, plain or gzip")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", a->output, "TUM file to write (one pose per scan, input order)")->required();
    cmd->add_flag("--odometry", a->odometry, "Odometry-only trajectory instead: last ODOM before each scan (file order)");
    cmd->callback([a, &run] { run = [a] { return run_reference(*a); }; });
  }
  {
    auto* cmd = eval->add_subcommand("degrade-odometry",
                                     "Re-integrate a CARMEN log's odometry with a scale error and heading bias");
    auto a = std::make_shared<DegradeArguments>();
    cmd->add_option("log", a->log, "CARMEN log, plain or gzip (FLASER)")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", a->output, "Degraded CARMEN log to write (plain text)")->required();
    cmd->add_option("--scale-error", a->options.scale_error, "Fraction added to every travelled distance (default 0.03)")
        ->check(CLI::Range(-0.5, 0.5));
    cmd->add_option("--heading-bias-deg-per-m", a->options.heading_bias_deg_per_m,
                    "Heading change added per metre travelled (default 1.0)")
        ->check(CLI::Range(-45.0, 45.0));
    cmd->add_option("--translation-noise-fraction", a->options.translation_noise_fraction,
                    "Std-dev of multiplicative distance noise (default 0)")
        ->check(CLI::Range(0.0, 0.5));
    cmd->add_option("--heading-noise-deg-per-sqrt-m", a->options.heading_noise_deg_per_sqrt_m,
                    "Std-dev of the heading random walk (default 0)")
        ->check(CLI::Range(0.0, 45.0));
    cmd->add_option("--seed", a->options.seed, "Seed of the noise (default 1)");
    cmd->footer("The FLASER pose fields and the ODOM line after each scan (the reference) are written unchanged;\n"
                "only the genuine ODOM lines are re-integrated, in file order. NEFF and other lines are dropped.");
    cmd->callback([a, &run] { run = [a] { return run_degrade(*a); }; });
  }
}

}  // namespace cairn::cli
