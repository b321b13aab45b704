#pragma once
// PNG figures of `cairn eval plot` (presentation only; the numbers come from mapping/evaluation):
//
//  * top view: the reference trajectory (grey line) and the aligned estimate (dots coloured by their
//    ATE translation error, with a colour bar in metres), x right / y up in the reference frame, equal
//    aspect, axes ticked in metres.
//  * error over time: the per-pose ATE translation error (metres) against seconds since the first
//    associated pose and, when given, the RPE translation error of each window, plotted at the window's
//    start.
//
// Both are drawn with cairo into fixed-size images and throw std::runtime_error naming the file when it
// cannot be written.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cairn::cli {

struct TimedValue {
  double time_s = 0.0;
  double value = 0.0;
};

struct TrajectoryPlotData {
  std::string title;                           // first line of each figure
  std::vector<Eigen::Vector2d> reference_xy;   // metres, every reference pose, file order
  std::vector<Eigen::Vector2d> estimate_xy;    // metres, aligned associated estimate poses
  std::vector<double> estimate_error_m;        // ATE translation error of each estimate_xy
  std::vector<TimedValue> ate_over_time_m;     // (s since first associated pose, ATE metres)
  std::vector<TimedValue> rpe_over_time_m;     // optional: (window start, RPE translation metres)
  std::string rpe_label;                       // legend text of the RPE line
};

void write_trajectory_top_view_png(const std::filesystem::path& path, const TrajectoryPlotData& data);
void write_error_over_time_png(const std::filesystem::path& path, const TrajectoryPlotData& data);

}  // namespace cairn::cli
