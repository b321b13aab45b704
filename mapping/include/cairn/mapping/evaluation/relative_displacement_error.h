#pragma once
// The relative displacement metric of Kümmerle et al. 2009 (thesis Table 7.1): for every relation
// (t1, t2, reference motion d*), take the estimated motion d = T(t1)^-1 T(t2) and the error
// e = d*^-1 d. The translational error is |t(e)| (metres), the rotational error |angle(e)| (degrees,
// angle wrapped to [-180, 180]). Reported: mean and standard deviation over all relations of the
// absolute errors and of their squares (m^2, deg^2), as the benchmark's evaluator does.
// The standard deviation is the population one (divide by N).

#include <cstddef>
#include <span>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/core/transform.h"
#include "cairn/mapping/evaluation/pose_relations.h"
#include "cairn/mapping/evaluation/trajectory_2d.h"

namespace cairn::mapping {

struct MeanStd {
  double mean = 0.0;
  double stddev = 0.0;
};

struct RelationError {
  double translational_m = 0.0;
  double rotational_deg = 0.0;  // absolute value, after wrapping
};

struct RelativeDisplacementStats {
  std::size_t relations = 0;            // relations evaluated
  MeanStd translational_abs_m;
  MeanStd translational_sq_m2;
  MeanStd rotational_abs_deg;
  MeanStd rotational_sq_deg2;
};

struct RelationEvaluationOptions {
  // A relation stamp matches the trajectory pose with the nearest stamp within this tolerance; the
  // benchmark's relations name scans by their exact timestamp.
  Duration stamp_tolerance = Duration::milliseconds(1);
  // If false, a relation whose stamps have no pose is an Error; if true, it is skipped and counted.
  bool skip_unmatched = false;
};

struct RelationEvaluation {
  RelativeDisplacementStats stats;
  std::size_t unmatched = 0;            // relations skipped (only with skip_unmatched)
  std::vector<RelationError> errors;    // one per evaluated relation, relations-file order
};

// The error of one relation, estimated motion vs reference motion (both T_first_second).
RelationError relation_error(const Rigid2d& estimated_T_first_second, const Rigid2d& reference_T_first_second);

// Mean/std of the absolute and squared errors. Empty input gives relations = 0 and zeros.
RelativeDisplacementStats summarize_relation_errors(std::span<const RelationError> errors);

// Evaluates `estimate` (any order; stamps should be unique) against relations matched by stamp.
// Error if the trajectory is empty or holds two poses with the same stamp (matching would be
// ambiguous: use evaluate_relations_by_index), or, unless skip_unmatched, a relation stamp has no
// pose within tolerance.
Result<RelationEvaluation> evaluate_relations(const Trajectory2d& estimate, std::span<const PoseRelation2d> relations,
                                              const RelationEvaluationOptions& options = {});

// Association by index instead of time (for logs with missing or quantised stamps): pose i of
// `estimate` corresponds to pose i of `reference`; relations are the pairs (i, i + step). Error if
// the sizes differ or step is 0.
Result<RelationEvaluation> evaluate_relations_by_index(const Trajectory2d& estimate, const Trajectory2d& reference,
                                                       std::size_t step);

}  // namespace cairn::mapping
