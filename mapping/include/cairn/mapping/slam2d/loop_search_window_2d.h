#pragma once
// Loop-closure search windows that grow with the uncertainty of the seed (LoopClosure2dOptions::
// window_growth_per_m, angular_window_growth_deg_per_m). The seed of a finished-submap / target pair
// comes from the current graph, so its error is bounded by the drift along the shortest path that
// joins the two submaps in the graph: consecutive submaps are joined by the distance between their
// origins (the distance travelled), and two submaps that a loop closure already ties together by
// length 0. Branch and bound returns the best score in its window however far that is from the
// seed, so a window much wider than the seed's error can trade a correct match for an alias a few
// metres away (parallel corridors), which is what these windows avoid.

#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cairn/mapping/slam2d/slam_2d_options.h"

namespace cairn::mapping {

// Shortest path length from submap `from` to every submap (index order of `origins`, their origins
// in the local frame), over edges between consecutive submaps (length: distance of their origins)
// and the given pairs of submaps joined by a loop closure (length 0). Throws std::out_of_range for
// `from` or a pair index outside `origins`.
std::vector<double> submap_path_lengths(const std::vector<Eigen::Vector2d>& origins,
                                        const std::vector<std::pair<std::size_t, std::size_t>>& closed_pairs,
                                        std::size_t from);

struct LoopSearchWindow2d {
  double linear_m = 0.0;     // half-width of the translation window
  double angular_deg = 0.0;  // half-width of the rotation window
};

// min(full window, min window + growth * path_length_m) per axis; the full window
// (linear/angular_search_window_*) when both growth rates are 0.
LoopSearchWindow2d loop_search_window(const LoopClosure2dOptions& options, double path_length_m);

}  // namespace cairn::mapping
