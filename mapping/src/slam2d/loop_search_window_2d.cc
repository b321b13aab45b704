#include "cairn/mapping/slam2d/loop_search_window_2d.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>

namespace cairn::mapping {

std::vector<double> submap_path_lengths(const std::vector<Eigen::Vector2d>& origins,
                                        const std::vector<std::pair<std::size_t, std::size_t>>& closed_pairs,
                                        std::size_t from) {
  const std::size_t n = origins.size();
  if (from >= n) throw std::out_of_range("submap_path_lengths: `from` outside the submaps");
  std::vector<std::vector<std::pair<std::size_t, double>>> edges(n);
  for (std::size_t s = 0; s + 1 < n; ++s) {
    const double d = (origins[s + 1] - origins[s]).norm();
    edges[s].emplace_back(s + 1, d);
    edges[s + 1].emplace_back(s, d);
  }
  for (const auto& [a, b] : closed_pairs) {
    if (a >= n || b >= n) throw std::out_of_range("submap_path_lengths: closed pair outside the submaps");
    edges[a].emplace_back(b, 0.0);
    edges[b].emplace_back(a, 0.0);
  }
  // Dijkstra (non-negative lengths).
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  dist[from] = 0.0;
  open.emplace(0.0, from);
  while (!open.empty()) {
    const auto [d, s] = open.top();
    open.pop();
    if (d > dist[s]) continue;
    for (const auto& [t, w] : edges[s]) {
      if (d + w < dist[t]) {
        dist[t] = d + w;
        open.emplace(dist[t], t);
      }
    }
  }
  return dist;
}

LoopSearchWindow2d loop_search_window(const LoopClosure2dOptions& o, double path_length_m) {
  LoopSearchWindow2d w{o.linear_search_window_m, o.angular_search_window_deg};
  if (!(o.window_growth_per_m > 0.0) && !(o.angular_window_growth_deg_per_m > 0.0)) return w;
  w.linear_m = std::min(w.linear_m, o.min_linear_search_window_m + o.window_growth_per_m * path_length_m);
  w.angular_deg =
      std::min(w.angular_deg, o.min_angular_search_window_deg + o.angular_window_growth_deg_per_m * path_length_m);
  return w;
}

}  // namespace cairn::mapping
