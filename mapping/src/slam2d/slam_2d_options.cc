#include "cairn/mapping/slam2d/slam_2d_options.h"

#include <optional>

namespace cairn::mapping {
namespace {

TsdfScanMatcher2dOptions read_matcher(std::optional<ConfigMap> map, TsdfScanMatcher2dOptions o) {
  if (!map) return o;
  o.max_iterations = map->optional<std::int32_t>("max_iterations", o.max_iterations, {1, 1000});
  o.huber_scale_m = map->optional<double>("huber_scale_m", o.huber_scale_m, {0.0, 10.0});
  o.min_valid_fraction = map->optional<double>("min_valid_fraction", o.min_valid_fraction, {0.0, 1.0});
  return o;
}

}  // namespace

Slam2dOptions read_slam2d_options(ConfigMap& root) {
  Slam2dOptions o;
  if (std::optional<ConfigMap> m = root.optional_map("range")) {
    o.local.min_range_m = m->optional<float>("min_m", o.local.min_range_m, {0.0F, 1000.0F});
    o.local.max_range_m = m->optional<float>("max_m", o.local.max_range_m, {0.0F, 1000.0F, true});
    if (o.local.max_range_m <= o.local.min_range_m) m->fail_at("max_m", "max_m must exceed min_m");
    o.local.voxel_filter_m = m->optional<double>("voxel_filter_m", o.local.voxel_filter_m, {0.0, 1.0});
  }
  if (std::optional<ConfigMap> m = root.optional_map("submaps")) {
    Submap2dOptions& s = o.local.submaps;
    s.fine_resolution_m = m->optional<double>("fine_resolution_m", s.fine_resolution_m, {0.0, 1.0, true});
    s.coarse_resolution_m = m->optional<double>("coarse_resolution_m", s.coarse_resolution_m, {0.0, 4.0, true});
    s.truncation_cells = m->optional<double>("truncation_cells", s.truncation_cells, {0.5, 50.0});
    s.insertions_per_submap = m->optional<std::uint32_t>("insertions_per_submap",
                                                         static_cast<std::uint32_t>(s.insertions_per_submap), {2, 100000});
    s.inserter.epsilon_m = m->optional<double>("epsilon_m", s.inserter.epsilon_m, {0.0, 1.0});
    s.inserter.sigma_per_m2 = m->optional<double>("sigma_per_m2", s.inserter.sigma_per_m2, {0.0, 1e6});
    s.inserter.free_space_weight = m->optional<double>("free_space_weight", s.inserter.free_space_weight, {0.0, 1.0});
    s.inserter.max_free_space_m = m->optional<double>("max_free_space_m", s.inserter.max_free_space_m, {0.0, 1000.0});
    s.inserter.max_weight = m->optional<double>("max_weight", s.inserter.max_weight, {0.0, 1e9, true});
  }
  if (std::optional<ConfigMap> m = root.optional_map("local_matching")) {
    LocalSlam2dOptions& l = o.local;
    l.rotation_search_window_deg = m->optional<double>("rotation_search_window_deg", l.rotation_search_window_deg, {0.0, 180.0});
    l.wide_rotation_search_window_deg =
        m->optional<double>("wide_rotation_search_window_deg", l.wide_rotation_search_window_deg, {0.0, 180.0});
    l.wide_search_min_fit_fraction =
        m->optional<double>("wide_search_min_fit_fraction", l.wide_search_min_fit_fraction, {0.0, 1.0});
    l.wide_search_max_fit_ratio = m->optional<double>("wide_search_max_fit_ratio", l.wide_search_max_fit_ratio, {0.0, 1.0});
    l.wide_translation_search_window_m =
        m->optional<double>("wide_translation_search_window_m", l.wide_translation_search_window_m, {0.0, 2.0});
    l.rotation_search_step_deg = m->optional<double>("rotation_search_step_deg", l.rotation_search_step_deg, {0.01, 45.0});
    l.translation_search_window_m =
        m->optional<double>("translation_search_window_m", l.translation_search_window_m, {0.0, 5.0});
    l.max_correction_m = m->optional<double>("max_correction_m", l.max_correction_m, {0.0, 100.0});
    l.max_correction_deg = m->optional<double>("max_correction_deg", l.max_correction_deg, {0.0, 180.0});
    l.coarse_matcher = read_matcher(m->optional_map("coarse"), l.coarse_matcher);
    l.fine_matcher = read_matcher(m->optional_map("fine"), l.fine_matcher);
  }
  if (std::optional<ConfigMap> m = root.optional_map("motion_filter")) {
    MotionFilter2dOptions& f = o.local.motion_filter;
    f.max_distance_m = m->optional<double>("max_distance_m", f.max_distance_m, {0.0, 100.0});
    f.max_angle_deg = m->optional<double>("max_angle_deg", f.max_angle_deg, {0.0, 360.0});
    f.max_time_s = m->optional<double>("max_time_s", f.max_time_s, {0.0, 1e6});
  }
  if (std::optional<ConfigMap> m = root.optional_map("pose_graph")) {
    PoseGraphWeights2dOptions& w = o.weights;
    const Range<double> sigma_m{0.0, 100.0, true};
    const Range<double> sigma_deg{0.0, 180.0, true};
    w.local_translation_sigma_m = m->optional<double>("local_translation_sigma_m", w.local_translation_sigma_m, sigma_m);
    w.local_rotation_sigma_deg = m->optional<double>("local_rotation_sigma_deg", w.local_rotation_sigma_deg, sigma_deg);
    w.odometry_translation_sigma_m =
        m->optional<double>("odometry_translation_sigma_m", w.odometry_translation_sigma_m, sigma_m);
    w.odometry_rotation_sigma_deg =
        m->optional<double>("odometry_rotation_sigma_deg", w.odometry_rotation_sigma_deg, sigma_deg);
    w.loop_translation_sigma_m = m->optional<double>("loop_translation_sigma_m", w.loop_translation_sigma_m, sigma_m);
    w.loop_rotation_sigma_deg = m->optional<double>("loop_rotation_sigma_deg", w.loop_rotation_sigma_deg, sigma_deg);
    o.loop_closure.huber_scale = m->optional<double>("huber_scale", o.loop_closure.huber_scale, {0.0, 1e6});
    o.loop_closure.optimizer_iterations =
        m->optional<std::int32_t>("max_iterations", o.loop_closure.optimizer_iterations, {1, 10000});
  }
  if (std::optional<ConfigMap> m = root.optional_map("loop_closure")) {
    LoopClosure2dOptions& c = o.loop_closure;
    c.enabled = m->optional<bool>("enabled", c.enabled);
    c.search_radius_m = m->optional<double>("search_radius_m", c.search_radius_m, {0.0, 1e4});
    c.scan_stride = m->optional<std::uint32_t>("scan_stride", static_cast<std::uint32_t>(c.scan_stride), {1, 100000});
    c.min_submap_separation = m->optional<std::uint32_t>(
        "min_submap_separation", static_cast<std::uint32_t>(c.min_submap_separation), {1, 100000});
    c.max_candidate_submaps = m->optional<std::uint32_t>(
        "max_candidate_submaps", static_cast<std::uint32_t>(c.max_candidate_submaps), {0, 100000});
    c.max_matches_per_submap_pair = m->optional<std::uint32_t>(
        "max_matches_per_submap_pair", static_cast<std::uint32_t>(c.max_matches_per_submap_pair), {0, 100000});
    c.optimize_every_n_nodes = m->optional<std::uint32_t>(
        "optimize_every_n_nodes", static_cast<std::uint32_t>(c.optimize_every_n_nodes), {0, 1000000});
    c.connected_linear_search_window_m =
        m->optional<double>("connected_linear_search_window_m", c.connected_linear_search_window_m, {0.0, 100.0});
    c.connected_angular_search_window_deg =
        m->optional<double>("connected_angular_search_window_deg", c.connected_angular_search_window_deg, {0.0, 180.0});
    c.connected_lookback_nodes = m->optional<std::uint32_t>(
        "connected_lookback_nodes", static_cast<std::uint32_t>(c.connected_lookback_nodes), {0, 1000000});
    c.max_cached_matchers = m->optional<std::uint32_t>(
        "max_cached_matchers", static_cast<std::uint32_t>(c.max_cached_matchers), {1, 100000});
    c.linear_search_window_m = m->optional<double>("linear_search_window_m", c.linear_search_window_m, {0.0, 100.0});
    c.angular_search_window_deg =
        m->optional<double>("angular_search_window_deg", c.angular_search_window_deg, {0.0, 180.0});
    c.angular_step_deg = m->optional<double>("angular_step_deg", c.angular_step_deg, {0.0, 45.0});
    c.depth = m->optional<std::int32_t>("depth", c.depth, {1, 16});
    c.max_mean_abs_tsdf_m = m->optional<double>("max_mean_abs_tsdf_m", c.max_mean_abs_tsdf_m, {0.0, 10.0, true});
    c.min_overlap_fraction = m->optional<double>("min_overlap_fraction", c.min_overlap_fraction, {0.0, 1.0});
    c.max_refined_mean_abs_tsdf_m =
        m->optional<double>("max_refined_mean_abs_tsdf_m", c.max_refined_mean_abs_tsdf_m, {0.0, 10.0, true});
    c.min_linear_search_window_m =
        m->optional<double>("min_linear_search_window_m", c.min_linear_search_window_m, {0.0, 100.0});
    c.min_angular_search_window_deg =
        m->optional<double>("min_angular_search_window_deg", c.min_angular_search_window_deg, {0.0, 180.0});
    c.window_growth_per_m = m->optional<double>("window_growth_per_m", c.window_growth_per_m, {0.0, 100.0});
    c.angular_window_growth_deg_per_m =
        m->optional<double>("angular_window_growth_deg_per_m", c.angular_window_growth_deg_per_m, {0.0, 180.0});
    c.threads = m->optional<std::uint32_t>("threads", static_cast<std::uint32_t>(c.threads), {1, 256});
    c.deterministic = m->optional<bool>("deterministic", c.deterministic);
  }
  if (std::optional<ConfigMap> m = root.optional_map("localization")) {
    Localization2dOptions& l = o.localization;
    l.max_mean_abs_tsdf_m = m->optional<double>("max_mean_abs_tsdf_m", l.max_mean_abs_tsdf_m, {0.0, 10.0, true});
    l.relocalization_max_mean_abs_tsdf_m = m->optional<double>(
        "relocalization_max_mean_abs_tsdf_m", l.relocalization_max_mean_abs_tsdf_m, {0.0, 10.0, true});
    l.candidate_submaps =
        m->optional<std::uint32_t>("candidate_submaps", static_cast<std::uint32_t>(l.candidate_submaps), {1, 1000});
  }
  root.finish();
  return o;
}

Slam2dOptions load_slam2d_options(const std::filesystem::path& path) {
  ConfigMap map = ConfigMap::load_file(path);
  return read_slam2d_options(map);
}

}  // namespace cairn::mapping
