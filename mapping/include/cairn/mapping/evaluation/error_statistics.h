#pragma once
// Summary statistics of a list of non-negative errors (metres or degrees), as trajectory metrics
// report them: RMSE, mean, median, 95th percentile and maximum. Percentiles interpolate linearly
// between order statistics (p = q (n - 1)). Empty input gives count 0 and zeros.

#include <cstddef>
#include <span>

namespace cairn::mapping {

struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;
  double max = 0.0;
};

ErrorStatistics summarize_errors(std::span<const double> errors);

}  // namespace cairn::mapping
