#include "cairn/sim/scenario.h"

#include <cmath>
#include <numbers>

#include "cairn/core/config_reader.h"
#include "cairn/sim/ouster_simulator.h"

namespace cairn::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Eigen::Vector3d vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
Eigen::Vector2d vec2(const std::array<double, 2>& a) { return {a[0], a[1]}; }

Rigid3d read_pose(ConfigMap& m, const Eigen::Vector3d& default_translation = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d t = m.has("center_m") ? vec3(m.required_array<double, 3>("center_m")) : default_translation;
  const auto rpy = m.optional_array<double, 3>("rotation_rpy_deg", {0.0, 0.0, 0.0});
  return Rigid3d::from_translation_rpy(t, rpy[0] * kDegToRad, rpy[1] * kDegToRad, rpy[2] * kDegToRad);
}

std::uint32_t read_material(ConfigMap& m, const World& world) {
  if (!m.has("material")) return 0;
  const auto name = m.required<std::string>("material");
  const auto index = world.find_material(name);
  if (!index) m.fail_at("material", "unknown material '" + name + "'", "a name from the top-level materials list");
  return *index;
}

void read_boxes(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("boxes")) {
    TriangleMesh mesh = make_box_mesh(vec3(m.required_array<double, 3>("size_m", {0.001, 1000.0})));
    mesh.transform(read_pose(m));
    world.add_mesh(mesh, read_material(m, world));
  }
}

// An inclined slab: footprint `length_m` x `width_m` starting at `start_m` along `yaw_deg`, top surface
// rising from `base_z_m` to `base_z_m + rise_m`; `thickness_m` below the top, or down to z = 0 when solid.
void read_ramps(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("ramps")) {
    const Eigen::Vector2d start = vec2(m.required_array<double, 2>("start_m"));
    const double length = m.required<double>("length_m", {0.01, 1000.0});
    const double width = m.required<double>("width_m", {0.01, 1000.0});
    const double yaw = m.optional<double>("yaw_deg", 0.0, {-360.0, 360.0}) * kDegToRad;
    const double base = m.optional<double>("base_z_m", 0.0, {-100.0, 100.0});
    const double rise = m.required<double>("rise_m", {-100.0, 100.0});
    const bool solid = m.optional<bool>("solid", false);
    const double thickness = m.optional<double>("thickness_m", 0.02, {0.001, 100.0});
    const Eigen::Vector2d f(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d l(-f.y(), f.x());
    std::array<Eigen::Vector3d, 8> c;
    const double s_of[4] = {0.0, length, length, 0.0};
    const double w_of[4] = {-width / 2, -width / 2, width / 2, width / 2};
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d xy = start + f * s_of[i] + l * w_of[i];
      const double z_top = base + rise * s_of[i] / length;
      const double z_bottom = solid ? 0.0 : z_top - thickness;
      c[static_cast<std::size_t>(i)] = Eigen::Vector3d(xy.x(), xy.y(), std::min(z_bottom, z_top - 0.001));
      c[static_cast<std::size_t>(i + 4)] = Eigen::Vector3d(xy.x(), xy.y(), z_top);
    }
    world.add_mesh(make_hexahedron_mesh(c), read_material(m, world));
  }
}

void read_cylinders(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("cylinders")) {
    const double radius = m.required<double>("radius_m", {0.001, 100.0});
    const double length = m.required<double>("length_m", {0.001, 1000.0});
    const int segments = m.optional<std::int32_t>("segments", 24, {3, 256});
    TriangleMesh mesh = make_cylinder_mesh(radius, length, segments);
    mesh.transform(read_pose(m));
    world.add_mesh(mesh, read_material(m, world));
  }
}

void read_stairs(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("stairs")) {
    const Eigen::Vector2d start = vec2(m.required_array<double, 2>("start_m"));
    const double yaw = m.optional<double>("yaw_deg", 0.0, {-360.0, 360.0}) * kDegToRad;
    const double width = m.required<double>("width_m", {0.01, 100.0});
    const int steps = m.required<std::int32_t>("steps", {1, 200});
    const double rise = m.required<double>("step_rise_m", {0.001, 2.0});
    const double run = m.required<double>("step_run_m", {0.01, 5.0});
    const double base = m.optional<double>("base_z_m", 0.0, {-100.0, 100.0});
    const std::uint32_t material = read_material(m, world);
    for (int i = 0; i < steps; ++i) {
      const double h = rise * (i + 1);
      TriangleMesh mesh = make_box_mesh(Eigen::Vector3d(run, width, h));
      const Eigen::Vector2d c = start + Eigen::Vector2d(std::cos(yaw), std::sin(yaw)) * (run * (i + 0.5));
      mesh.transform(Rigid3d::from_translation_rpy(Eigen::Vector3d(c.x(), c.y(), base + h / 2), 0, 0, yaw));
      world.add_mesh(mesh, material);
    }
  }
}

// Heights given row by row (`heights_m`, rows x cols), or generated as waves.
void read_heightfields(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("heightfields")) {
    const Eigen::Vector2d origin = vec2(m.required_array<double, 2>("origin_m"));
    const double cell = m.required<double>("cell_m", {0.005, 100.0});
    const int rows = m.required<std::int32_t>("rows", {2, 4096});
    const int cols = m.required<std::int32_t>("cols", {2, 4096});
    const double base = m.optional<double>("base_z_m", 0.0, {-100.0, 100.0});
    std::vector<double> heights;
    if (m.has("heights_m")) {
      heights = m.required_list<double>("heights_m");
      if (heights.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
        m.fail_at("heights_m", "expected rows x cols values");
      }
      for (double& h : heights) h += base;
    } else if (auto waves = m.optional_map("waves")) {
      const double amplitude = waves->required<double>("amplitude_m", {0.0, 10.0});
      const double wavelength = waves->required<double>("wavelength_m", {0.01, 1000.0});
      const double direction = waves->optional<double>("direction_deg", 0.0, {-360.0, 360.0}) * kDegToRad;
      const double offset = waves->optional<double>("offset_m", amplitude, {-100.0, 100.0});
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
          const double s = c * cell * std::cos(direction) + r * cell * std::sin(direction);
          heights.push_back(base + offset + amplitude * std::sin(2.0 * std::numbers::pi * s / wavelength));
        }
      }
    } else {
      m.fail("a heightfield needs 'heights_m' or 'waves'");
    }
    TriangleMesh mesh = make_heightfield_mesh(heights, rows, cols, cell);
    mesh.transform(Rigid3d(Eigen::Vector3d(origin.x(), origin.y(), 0.0), Eigen::Quaterniond::Identity()));
    world.add_mesh(mesh, read_material(m, world));
  }
}

void read_meshes(ConfigMap& top, World& world, const std::filesystem::path& dir) {
  for (ConfigMap m : top.optional_map_list("meshes")) {
    const std::filesystem::path file = dir / m.required<std::string>("file");
    const double scale = m.optional<double>("scale", 1.0, {1e-6, 1e6});
    const Rigid3d pose = read_pose(m);
    world.add_mesh_file(file, pose, scale, read_material(m, world));
  }
}

void read_fog(ConfigMap& top, World& world) {
  for (ConfigMap m : top.optional_map_list("fog")) {
    FogRegion fog;
    fog.min_m = vec3(m.required_array<double, 3>("min_m"));
    fog.max_m = vec3(m.required_array<double, 3>("max_m"));
    fog.density_per_m = m.required<double>("density_per_m", {0.0, 100.0});
    fog.start_s = m.optional<double>("start_s", 0.0, {0.0, 1e6});
    fog.fill_s = m.optional<double>("fill_s", 0.0, {0.0, 1e6});
    if ((fog.max_m.array() <= fog.min_m.array()).any()) m.fail_at("max_m", "max_m must exceed min_m on every axis");
    world.add_fog(fog);
  }
}

RobotOptions read_robot(ConfigMap m) {
  RobotOptions r;
  r.track_width_m = m.optional<double>("track_width_m", r.track_width_m, {0.05, 5.0});
  r.track_length_m = m.optional<double>("track_length_m", r.track_length_m, {0.05, 5.0});
  r.base_height_m = m.optional<double>("base_height_m", r.base_height_m, {-2.0, 2.0});
  r.start_m = vec2(m.required_array<double, 2>("start_m"));
  r.start_yaw_deg = m.optional<double>("start_yaw_deg", 0.0, {-360.0, 360.0});
  r.start_z_m = m.optional<double>("start_z_m", 0.0, {-100.0, 100.0});
  r.max_step_m = m.optional<double>("max_step_m", r.max_step_m, {0.01, 2.0});
  r.turn_rate_deg_s = m.optional<double>("turn_rate_deg_s", r.turn_rate_deg_s, {1.0, 360.0});
  r.smoothing_s = m.optional<double>("smoothing_s", r.smoothing_s, {0.0, 2.0});
  r.loop_path = m.optional<bool>("loop_path", false);
  r.drive = m.optional_enum<DriveMode>("drive", DriveMode::kScripted,
                                       {{"scripted", DriveMode::kScripted}, {"commanded", DriveMode::kCommanded}});
  r.command_timeout_s = m.optional<double>("command_timeout_s", r.command_timeout_s, {0.01, 10.0});
  r.max_track_acceleration_m_s2 =
      m.optional<double>("max_track_acceleration_m_s2", r.max_track_acceleration_m_s2, {0.01, 50.0});
  r.max_track_speed_m_s = m.optional<double>("max_track_speed_m_s", r.max_track_speed_m_s, {0.01, 10.0});
  for (ConfigMap s : m.optional_map_list("path")) {
    PathStep step;
    if (s.has("wait_s")) {
      step.wait_s = s.required<double>("wait_s", {0.0, 1e5});
    } else {
      step.to_m = vec2(s.required_array<double, 2>("to_m"));
      step.speed_m_s = s.optional<double>("speed_m_s", step.speed_m_s, {0.01, 5.0});
    }
    r.path.push_back(step);
  }
  for (ConfigMap s : m.optional_map_list("slip_regions")) {
    SlipRegion region;
    region.min_m = vec2(s.required_array<double, 2>("min_m"));
    region.max_m = vec2(s.required_array<double, 2>("max_m"));
    region.slip = s.required<double>("slip", {0.0, 0.95});
    region.jitter = s.optional<double>("jitter", 0.0, {0.0, 0.5});
    r.slip_regions.push_back(region);
  }
  return r;
}

void read_vlp16(ConfigMap& v, Scenario& s) {
  Vlp16Options& o = s.vlp16;
  o.enabled = true;
  o.source = v.optional<std::string>("source", o.source);
  o.rpm = v.optional<double>("rpm", o.rpm, {300.0, 1200.0});
  o.range_noise_m = v.optional<double>("range_noise_m", o.range_noise_m, {0.0, 1.0});
  o.start_azimuth_deg = v.optional<double>("start_azimuth_deg", 0.0, {0.0, 360.0});
  o.max_range_m = v.optional<double>("max_range_m", o.max_range_m, {1.0, 130.0});
  o.fog_backscatter = v.optional<double>("fog_backscatter", o.fog_backscatter, {0.0, 1.0});
  o.actuator_phase_deg = v.optional<double>("actuator_phase_deg", 0.0, {0.0, 360.0});
  o.actuator_speed_variation = v.optional<double>("actuator_speed_variation", 0.0, {0.0, 0.2});
  o.actuator_speed_variation_period_s =
      v.optional<double>("actuator_speed_variation_period_s", o.actuator_speed_variation_period_s, {0.1, 600.0});
  o.index_pulse_jitter_s = v.optional<double>("index_pulse_jitter_s", o.index_pulse_jitter_s, {0.0, 0.01});
}

void read_ouster(ConfigMap& v, Scenario& s) {
  OusterOptions& o = s.ouster;
  o.enabled = true;
  o.source = v.optional<std::string>("source", o.source);
  o.mode = v.optional<std::string>("mode", o.mode);
  if (ouster_mode_columns(o.mode) == 0) {
    v.fail_at("mode", "unsupported Ouster mode '" + o.mode + "'", "1024x10 or 2048x10");
  }
  o.range_noise_m = v.optional<double>("range_noise_m", o.range_noise_m, {0.0, 1.0});
  o.max_range_m = v.optional<double>("max_range_m", o.max_range_m, {1.0, 500.0});
  o.fog_backscatter = v.optional<double>("fog_backscatter", o.fog_backscatter, {0.0, 1.0});
  o.imu_source = v.optional<std::string>("imu_source", "");
}

void read_sensors(ConfigMap m, Scenario& s) {
  // The lidar: `vlp16: {...}` (the original key), or `lidar: {type: vlp16 | ouster_os0_128, ...}`.
  if (m.has("vlp16") && m.has("lidar")) m.fail_at("lidar", "both 'vlp16' and 'lidar' given", "one lidar");
  if (auto v = m.optional_map("vlp16")) read_vlp16(*v, s);
  if (auto v = m.optional_map("lidar")) {
    const auto type = v->required<std::string>("type");
    if (type == "vlp16") {
      read_vlp16(*v, s);
    } else if (type == "ouster_os0_128") {
      read_ouster(*v, s);
    } else {
      v->fail_at("type", "unknown lidar type '" + type + "'", "vlp16 or ouster_os0_128");
    }
  }
  if (auto v = m.optional_map("imu")) {
    ImuOptions& o = s.imu;
    o.enabled = true;
    o.source = v->optional<std::string>("source", o.source);
    o.rate_hz = v->optional<double>("rate_hz", o.rate_hz, {100.0, 400.0});
    o.gyro_noise_deg_s_sqrt_hz = v->optional<double>("gyro_noise_deg_s_sqrt_hz", o.gyro_noise_deg_s_sqrt_hz, {0.0, 10.0});
    o.accel_noise_ug_sqrt_hz = v->optional<double>("accel_noise_ug_sqrt_hz", o.accel_noise_ug_sqrt_hz, {0.0, 1e5});
    o.gyro_bias_stability_deg_h = v->optional<double>("gyro_bias_stability_deg_h", o.gyro_bias_stability_deg_h, {0.0, 1e4});
    o.accel_bias_stability_mg = v->optional<double>("accel_bias_stability_mg", o.accel_bias_stability_mg, {0.0, 100.0});
  }
  if (auto v = m.optional_map("tracks")) {
    TracksOptions& o = s.tracks;
    o.enabled = true;
    o.source = v->optional<std::string>("source", o.source);
    o.sync_period_s = v->optional<double>("sync_period_s", o.sync_period_s, {0.001, 1.0});
    o.heartbeat_period_s = v->optional<double>("heartbeat_period_s", o.heartbeat_period_s, {0.01, 10.0});
    o.counts_per_motor_rev = v->optional<double>("counts_per_motor_rev", o.counts_per_motor_rev, {1.0, 1e7});
    o.gear_ratio = v->optional<double>("gear_ratio", o.gear_ratio, {0.01, 1000.0});
    o.sprocket_radius_m = v->optional<double>("sprocket_radius_m", o.sprocket_radius_m, {0.001, 2.0});
    o.speed_noise_m_s = v->optional<double>("speed_noise_m_s", o.speed_noise_m_s, {0.0, 1.0});
  }
  if (auto v = m.optional_map("radar")) {
    RadarOptions& o = s.radar;
    o.enabled = true;
    o.source = v->optional<std::string>("source", o.source);
    o.rate_hz = v->optional<double>("rate_hz", o.rate_hz, {1.0, 30.0});
    o.fov_azimuth_deg = v->optional<double>("fov_azimuth_deg", o.fov_azimuth_deg, {1.0, 180.0});
    o.fov_elevation_deg = v->optional<double>("fov_elevation_deg", o.fov_elevation_deg, {0.0, 90.0});
    o.azimuth_rays = v->optional<std::int32_t>("azimuth_rays", o.azimuth_rays, {1, 1024});
    o.elevation_rays = v->optional<std::int32_t>("elevation_rays", o.elevation_rays, {1, 256});
    o.max_range_m = v->optional<double>("max_range_m", o.max_range_m, {0.5, 200.0});
    o.position_noise_m = v->optional<double>("position_noise_m", o.position_noise_m, {0.0, 1.0});
    o.detection_probability = v->optional<double>("detection_probability", o.detection_probability, {0.0, 1.0});
    o.max_detections = v->optional<std::uint32_t>("max_detections", o.max_detections, {1U, 1000U});
  }
  if (auto v = m.optional_map("dosimeter")) {
    DosimeterOptions& o = s.dosimeter;
    o.enabled = true;
    o.source = v->optional<std::string>("source", o.source);
    for (ConfigMap r : v->optional_map_list("sources")) {
      RadiationSource source;
      source.position_m = vec3(r.required_array<double, 3>("position_m"));
      source.dose_rate_usv_h_at_1m = r.required<double>("dose_rate_usv_h_at_1m", {0.0, 1e6});
      o.sources.push_back(source);
    }
    o.background_usv_h = v->optional<double>("background_usv_h", o.background_usv_h, {0.0, 1e3});
    o.attenuation_per_m = v->optional<double>("attenuation_per_m", o.attenuation_per_m, {0.0, 1e3});
    o.cpm_per_usv_h = v->optional<double>("cpm_per_usv_h", o.cpm_per_usv_h, {1.0, 1e6});
    o.device_id = v->optional<std::uint32_t>("device_id", o.device_id, {0U, 99999U});
  }
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file) {
  ConfigMap top = ConfigMap::load_file(file);
  Scenario s;
  s.file = file;
  s.name = file.stem().string();
  const std::filesystem::path dir = file.parent_path();
  s.description = top.optional<std::string>("description", "");
  s.profile = dir / top.required<std::string>("profile");
  s.duration_s = top.optional<double>("duration_s", s.duration_s, {0.01, 1e5});
  s.start_time_s = top.optional<double>("start_time_s", s.start_time_s, {0.0, 1e9});
  auto world = std::make_shared<World>();
  for (ConfigMap m : top.optional_map_list("materials")) {
    Material material;
    material.name = m.required<std::string>("name");
    material.reflectivity = m.required<double>("reflectivity", {0.0, 1.0});
    world->add_material(material);
  }
  if (auto w = top.optional_map("world")) {
    read_boxes(*w, *world);
    read_ramps(*w, *world);
    read_cylinders(*w, *world);
    read_stairs(*w, *world);
    read_heightfields(*w, *world);
    read_meshes(*w, *world, dir);
    read_fog(*w, *world);
  }
  s.robot = read_robot(top.required_map("robot"));
  read_sensors(top.required_map("sensors"), s);
  top.finish();
  world->commit();
  s.world = std::move(world);
  return s;
}

}  // namespace cairn::sim
