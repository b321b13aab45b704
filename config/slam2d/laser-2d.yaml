# 2D SLAM parameters for the classic CARMEN laser logs (SICK LMS, 180 deg, 1 or 0.5 deg steps), read
# by `cairn map` for profiles/laser-2d.yaml. Keys and units: config/README.md ("slam2d").
range:
  min_m: 0.1
  max_m: 30.0              # longer readings are used neither for matching nor for the map
  voxel_filter_m: 0.05     # matching points: one per 5 cm cell

submaps:
  fine_resolution_m: 0.05
  coarse_resolution_m: 0.1
  truncation_cells: 3.0    # tau = 0.15 m fine, 0.3 m coarse
  insertions_per_submap: 20
  free_space_weight: 0.3
  max_free_space_m: 0.6    # free-space carving only this far in front of a hit

local_matching:
  rotation_search_window_deg: 3.0
  rotation_search_step_deg: 1.0
  translation_search_window_m: 0.1
  max_correction_m: 0.5
  max_correction_deg: 10.0
  # Escalation for odometry that is badly off (in-place turns on slipping wheels, csail's odometry at
  # 0.16 m and 6 deg per scan): a scan whose narrow match fits poorly (mean min(|Phi|, tau) above
  # 0.3 tau on the coarse grid) is searched again over +-45 deg and +-0.5 m, and that result is kept
  # only if it fits below 0.85x the narrow fit. The fit thresholds come from the fit distributions
  # alone (freiburg-079's scans fit below 0.3 tau in 99 %; the wide results that fit far better lie
  # below 0.85x). The windows are generous bounds: at +-15 and +-20 deg aces still lost turns, from
  # +-25 to +-60 deg the results were the same; +-0.1 and +-0.3 m left csail failing (2026-12-25).
  wide_rotation_search_window_deg: 45.0
  wide_translation_search_window_m: 0.5
  wide_search_min_fit_fraction: 0.3
  wide_search_max_fit_ratio: 0.85
  coarse: {max_iterations: 20, huber_scale_m: 0.1}
  fine: {max_iterations: 20, huber_scale_m: 0.05}

motion_filter:
  max_distance_m: 0.2
  max_angle_deg: 5.0
  max_time_s: 5.0

pose_graph:
  local_translation_sigma_m: 0.02
  local_rotation_sigma_deg: 0.5
  odometry_translation_sigma_m: 0.2
  odometry_rotation_sigma_deg: 3.0
  loop_translation_sigma_m: 0.05
  loop_rotation_sigma_deg: 1.0
  huber_scale: 10.0
  max_iterations: 30

loop_closure:
  enabled: true
  search_radius_m: 15.0
  scan_stride: 3
  min_submap_separation: 2
  linear_search_window_m: 4.0
  angular_search_window_deg: 30.0
  depth: 7
  max_mean_abs_tsdf_m: 0.12
  min_overlap_fraction: 0.3
  max_refined_mean_abs_tsdf_m: 0.08
  # Windows grown with the seed's uncertainty: +-(1 m + 0.1 * L), +-(10 deg + 1 deg * L) for L metres
  # of shortest path between the two submaps through consecutive submaps and existing closures,
  # capped at the windows above (mapping/.../slam2d/loop_search_window_2d.h). The seed comes from the
  # graph, so its error is the drift along that path; 10 % and 1 deg/m are far above this local
  # SLAM's drift: on freiburg-079 with the full +-4 m window the accepted closures' correction from
  # the seed was 2 cm median, 0.3 m at the 90th percentile, and a separate cluster of 66 at 2-3.6 m
  # (aliases between parallel corridors, found to pull the map apart). 2 %..10 % gave the same
  # freiburg-079 result; 10 % is the loosest tried and the one that left intel and aces (as is and
  # degraded) at their old figures (measured 2026-12-24, docs/BENCHMARKS.md).
  min_linear_search_window_m: 1.0
  min_angular_search_window_deg: 10.0
  window_growth_per_m: 0.1
  angular_window_growth_deg_per_m: 1.0
  threads: 2
  deterministic: true
  # Search budget (Freiburg 079 ran 161k searches and 268 solves without it): per finished submap
  # every scan_stride-th scan against the nearest 6 finished submaps in the radius, a pair stops after
  # 3 accepted matches, and the graph is solved once 50 new scan nodes have arrived.
  max_candidate_submaps: 6
  max_matches_per_submap_pair: 3
  optimize_every_n_nodes: 50
  max_cached_matchers: 16   # ~5 MB of pyramid each
  # Narrow window (+-1 m, +-10 deg would be) for targets that already hold a closure from the last 100
  # scan nodes: off. It cut intel's CPU time 5.2 -> 4.0 s but made aces with degraded odometry worse
  # (ATE 0.19 -> 0.37..0.60 m for 1..2 m windows).
  connected_linear_search_window_m: 0.0
  connected_angular_search_window_deg: 0.0
  connected_lookback_nodes: 100
