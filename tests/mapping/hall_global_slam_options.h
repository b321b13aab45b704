#pragma once
// Submap and back-end options of the GlobalSlam3d tests (global_slam_3d_test.cc,
// global_slam_3d_state_test.cc): the synthetic hall of synthetic_scene_3d.h at 0.2 m / 0.6 m voxels.

#include "cairn/mapping/slam3d/global_slam_3d.h"
#include "cairn/mapping/slam3d/submap_3d.h"

namespace cairn::testing {

inline mapping::Submap3dOptions hall_submap_options() {
  mapping::Submap3dOptions o;
  o.map.finest_resolution_m = 0.2;
  o.map.levels = 2;
  o.map.level_scale = 3.0;
  o.inserter.update_rule = mapping::TsdfUpdateRule::kApproximateEuclidean;  // distances along the normal, as the odometry inserts
  o.insertions_per_submap = 10;
  return o;
}

inline mapping::GlobalSlam3dOptions hall_global_slam_options(bool lockstep) {
  mapping::GlobalSlam3dOptions o;
  o.pose_graph.num_threads = 1;
  o.matcher.map_level = 0;
  o.matcher.linear_search_window_xy_m = 2.5;
  o.matcher.linear_search_window_z_m = 0.3;
  o.matcher.angular_search_window_deg = 16.0;
  o.matcher.depth = 5;
  // Correct revisits score 0.13-0.22 m here (points on surfaces the submap never saw count tau = 0.6 m),
  // views of other places 0.3 m and more.
  o.matcher.max_mean_abs_tsdf_m = 0.22;
  o.matcher.min_overlap_fraction = 0.5;
  o.search_pool.num_threads = 2;
  o.search_pool.max_queued_jobs = 1024;
  o.max_constraint_distance_m = 6.0;
  o.max_candidate_submaps = 3;
  o.search_every_nth_sweep = 5;
  o.sweeps_per_finished_submap = 2;
  o.optimize_every_n_sweeps = 10;
  o.max_points_per_search = 400;
  o.matching_voxel_m = 0.3;
  o.lockstep = lockstep;
  return o;
}

}  // namespace cairn::testing
