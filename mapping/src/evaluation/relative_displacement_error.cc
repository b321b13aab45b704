#include "cairn/mapping/evaluation/relative_displacement_error.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace cairn::mapping {
namespace {

MeanStd mean_std(std::span<const RelationError> errors, double (*value)(const RelationError&)) {
  MeanStd out;
  if (errors.empty()) return out;
  double sum = 0.0;
  for (const RelationError& e : errors) sum += value(e);
  const double n = static_cast<double>(errors.size());
  out.mean = sum / n;
  double sq = 0.0;
  for (const RelationError& e : errors) {
    const double d = value(e) - out.mean;
    sq += d * d;
  }
  out.stddev = std::sqrt(sq / n);
  return out;
}

}  // namespace

RelationError relation_error(const Rigid2d& estimated_T_first_second, const Rigid2d& reference_T_first_second) {
  const Rigid2d e = reference_T_first_second.inverse() * estimated_T_first_second;
  RelationError out;
  out.translational_m = e.translation().norm();
  out.rotational_deg = std::fabs(std::atan2(std::sin(e.angle_rad()), std::cos(e.angle_rad()))) * 180.0 /
                       std::numbers::pi;
  return out;
}

RelativeDisplacementStats summarize_relation_errors(std::span<const RelationError> errors) {
  RelativeDisplacementStats s;
  s.relations = errors.size();
  s.translational_abs_m = mean_std(errors, [](const RelationError& e) { return e.translational_m; });
  s.translational_sq_m2 = mean_std(errors, [](const RelationError& e) { return e.translational_m * e.translational_m; });
  s.rotational_abs_deg = mean_std(errors, [](const RelationError& e) { return e.rotational_deg; });
  s.rotational_sq_deg2 = mean_std(errors, [](const RelationError& e) { return e.rotational_deg * e.rotational_deg; });
  return s;
}

Result<RelationEvaluation> evaluate_relations(const Trajectory2d& estimate, std::span<const PoseRelation2d> relations,
                                              const RelationEvaluationOptions& options) {
  if (estimate.empty()) return Error{"the estimated trajectory is empty"};
  std::vector<std::size_t> order(estimate.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return estimate[a].stamp < estimate[b].stamp; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (estimate[order[i]].stamp == estimate[order[i - 1]].stamp) {
      return Error{"the estimated trajectory has two poses at " + std::to_string(estimate[order[i]].stamp.to_seconds()) +
                   " s; match by index instead"};
    }
  }
  const auto find = [&](Time t) -> const StampedPose2d* {
    const auto it = std::lower_bound(order.begin(), order.end(), t,
                                     [&](std::size_t a, Time value) { return estimate[a].stamp < value; });
    const StampedPose2d* best = nullptr;
    Duration best_gap = options.stamp_tolerance;
    if (it != order.end()) {
      const Duration gap = estimate[*it].stamp - t;
      if (gap <= best_gap) {
        best = &estimate[*it];
        best_gap = gap;
      }
    }
    if (it != order.begin()) {
      const Duration gap = t - estimate[*(it - 1)].stamp;
      if (gap <= best_gap) best = &estimate[*(it - 1)];
    }
    return best;
  };
  RelationEvaluation out;
  for (std::size_t i = 0; i < relations.size(); ++i) {
    const PoseRelation2d& r = relations[i];
    const StampedPose2d* a = find(r.first_stamp);
    const StampedPose2d* b = find(r.second_stamp);
    if (a == nullptr || b == nullptr) {
      if (!options.skip_unmatched) {
        return Error{"relation " + std::to_string(i + 1) + " (" + std::to_string(r.first_stamp.to_seconds()) + " -> " +
                     std::to_string(r.second_stamp.to_seconds()) + " s) has no estimated pose within tolerance"};
      }
      ++out.unmatched;
      continue;
    }
    out.errors.push_back(relation_error(a->T_world_sensor.inverse() * b->T_world_sensor, r.T_first_second));
  }
  out.stats = summarize_relation_errors(out.errors);
  return out;
}

Result<RelationEvaluation> evaluate_relations_by_index(const Trajectory2d& estimate, const Trajectory2d& reference,
                                                       std::size_t step) {
  if (step == 0) return Error{"relation step must be at least 1"};
  if (estimate.size() != reference.size()) {
    return Error{"estimate has " + std::to_string(estimate.size()) + " poses, reference " +
                 std::to_string(reference.size())};
  }
  RelationEvaluation out;
  for (std::size_t i = 0; i + step < reference.size(); ++i) {
    const Rigid2d est = estimate[i].T_world_sensor.inverse() * estimate[i + step].T_world_sensor;
    const Rigid2d ref = reference[i].T_world_sensor.inverse() * reference[i + step].T_world_sensor;
    out.errors.push_back(relation_error(est, ref));
  }
  out.stats = summarize_relation_errors(out.errors);
  return out;
}

}  // namespace cairn::mapping
