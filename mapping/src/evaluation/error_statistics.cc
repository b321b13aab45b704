#include "cairn/mapping/evaluation/error_statistics.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cairn::mapping {
namespace {

double quantile(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double f = position - static_cast<double>(below);
  return sorted[below] * (1.0 - f) + sorted[above] * f;
}

}  // namespace

ErrorStatistics summarize_errors(std::span<const double> errors) {
  ErrorStatistics s;
  if (errors.empty()) return s;
  std::vector<double> sorted(errors.begin(), errors.end());
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const double e : sorted) {
    sum += e;
    sum_sq += e * e;
  }
  const double n = static_cast<double>(sorted.size());
  s.count = sorted.size();
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  s.median = quantile(sorted, 0.5);
  s.p95 = quantile(sorted, 0.95);
  s.max = sorted.back();
  return s;
}

}  // namespace cairn::mapping
