// The simulated Ouster OS0-128 packets decode with cairn's Ouster packet format, scan batcher and XYZ
// table (drivers/ouster) onto the simulated geometry, with the column timing of protocols.md §2.6; the
// shipped metadata files are the simulator's; the scenario's lidar key is strict.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include "cairn/core/config_error.h"
#include "cairn/drivers/ouster/ouster_imu_packet.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_packet_format.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"
#include "cairn/drivers/ouster/ouster_xyz.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/ouster_simulator.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"
#include "cairn/sim/trajectory.h"

namespace cairn::sim {
namespace {

constexpr double kWallX = 5.0;
const Time kStart = Time::from_seconds(100.0);

struct Packet {
  Time receive_time;
  std::vector<std::byte> bytes;
};

drivers::OusterMetadata metadata_for(const std::string& mode) {
  auto md = drivers::parse_ouster_metadata(os0_128_metadata_json(mode));
  EXPECT_TRUE(md.ok()) << (md.ok() ? "" : md.error().message);
  return std::move(*md);
}

std::vector<Packet> simulate(const std::string& mode, double noise_m, const World& world, const Trajectory& trajectory,
                             const MountModel& mount, double duration_s) {
  OusterOptions options;
  options.enabled = true;
  options.mode = mode;
  options.range_noise_m = noise_m;
  OusterSimulator sim(options, metadata_for(mode), world, trajectory, mount, 3, kStart, duration_s, 7);
  std::vector<Packet> packets;
  const EmitFn emit = [&](Time t, std::uint16_t stream, std::span<const std::byte> bytes) {
    EXPECT_EQ(stream, 3U);
    packets.push_back({t, {bytes.begin(), bytes.end()}});
  };
  Time last = Time::min();
  while (sim.next_time() != Time::max()) {
    EXPECT_GE(sim.next_time(), last);
    last = sim.next_time();
    sim.emit_next(emit);
  }
  return packets;
}

std::vector<drivers::OusterLidarScan> decode(const drivers::OusterMetadata& md, const std::vector<Packet>& packets) {
  auto format = drivers::OusterPacketFormat::from_metadata(md);
  EXPECT_TRUE(format.ok());
  drivers::OusterScanBatcher batcher(*format, md.columns_per_frame);
  std::vector<drivers::OusterLidarScan> scans;
  for (const Packet& p : packets) {
    auto r = batcher.add_packet(p.bytes);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (r.ok() && r->has_value()) scans.push_back(std::move(**r));
  }
  if (auto last = batcher.flush()) scans.push_back(std::move(*last));
  EXPECT_EQ(batcher.stats().packets_rejected, 0U);
  EXPECT_EQ(batcher.stats().columns_invalid, 0U);
  return scans;
}

std::shared_ptr<World> wall_world(double reflectivity) {
  auto world = std::make_shared<World>();
  const std::uint32_t material = world->add_material(Material{"wall", reflectivity});
  TriangleMesh wall = make_box_mesh(Eigen::Vector3d(0.2, 40.0, 40.0));
  wall.transform(Rigid3d(Eigen::Vector3d(kWallX + 0.1, 0.0, 0.0), Eigen::Quaterniond::Identity()));
  world->add_mesh(wall, material);
  world->commit();
  return world;
}

RobotOptions static_robot() {
  RobotOptions robot;
  robot.base_height_m = 0.5;
  return robot;
}

// Every decoded point, put in the world with the pose at its column's timestamp, lies on the wall.
void expect_points_on_wall(const std::string& mode, double noise_m, const Trajectory& trajectory,
                           const MountModel& mount, double duration_s, std::size_t min_points) {
  const auto world = wall_world(0.6);
  const drivers::OusterMetadata md = metadata_for(mode);
  const auto packets = simulate(mode, noise_m, *world, trajectory, mount, duration_s);
  const auto scans = decode(md, packets);
  const drivers::OusterXyzLut lut(md);
  std::size_t checked = 0;
  std::size_t zeros = 0;
  double worst = 0.0;
  for (const auto& scan : scans) {
    const auto& range = *scan.field(drivers::OusterField::kRange);
    const auto& reflectivity = *scan.field(drivers::OusterField::kReflectivity);
    for (int m = 0; m < scan.width; ++m) {
      const double t = static_cast<double>(static_cast<std::int64_t>(scan.timestamp_ns[m]) - kStart.ns()) * 1e-9;
      const Rigid3d T = trajectory.pose(t) * mount.T_base_sensor(t);
      for (int row = 0; row < scan.height; ++row) {
        const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(scan.width) + m;
        if (range[i] == 0) {
          ++zeros;
          continue;
        }
        const auto p = lut.point(row, scan.measurement_id[m], range[i]);
        const Eigen::Vector3d w = T * Eigen::Vector3d(p[0], p[1], p[2]);
        worst = std::max(worst, std::abs(w.x() - kWallX));
        ASSERT_EQ(reflectivity[i], 60U);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, min_points);
  EXPECT_GT(zeros, checked / 2) << "rays away from the wall must come back empty";
  // 5 sigma of noise, 0.5 mm rounding of the range, float precision of the LUT at 5 m.
  EXPECT_LT(worst, 5.0 * noise_m + 0.001) << "over " << checked << " points";
}

TEST(OusterSimulator, NoiselessPointsDecodeOntoAFlatWallWithin1mm) {
  const auto world = wall_world(0.6);
  const Trajectory trajectory(*world, static_robot(), 0.2, 1);
  daemon::SourceOptions source;
  source.T_base_sensor = Rigid3d::from_translation_rpy(Eigen::Vector3d(0.1, 0.0, 0.6), 0.0, 0.0, 0.3);
  const MountModel mount(source);
  expect_points_on_wall("1024x10", 0.0, trajectory, mount, 0.2, 20000);
  expect_points_on_wall("2048x10", 0.0, trajectory, mount, 0.1, 20000);
}

TEST(OusterSimulator, NoisyPointsOfAMovingRobotLieOnTheWallAtTheirColumnTimes) {
  const auto world = wall_world(0.6);
  RobotOptions robot = static_robot();
  robot.path.push_back(PathStep{Eigen::Vector2d(3.0, 0.0), 1.5, 0.0});  // fast: a wrong column time shows
  const Trajectory trajectory(*world, robot, 0.3, 1);
  ASSERT_GT(trajectory.distance_m(), 0.2);
  daemon::SourceOptions source;
  source.T_base_sensor = Rigid3d::from_translation_rpy(Eigen::Vector3d(0.1, 0.0, 0.6), 0.0, 0.0, 0.0);
  const MountModel mount(source);
  expect_points_on_wall("1024x10", 0.01, trajectory, mount, 0.3, 30000);
}

TEST(OusterSimulator, ColumnTimestampsFollowTheFrameTimingAndIdsIncrease) {
  auto world = std::make_shared<World>();
  world->commit();
  const Trajectory trajectory(*world, static_robot(), 0.5, 1);
  const MountModel mount(daemon::SourceOptions{});
  for (const std::string mode : {"1024x10", "2048x10"}) {
    SCOPED_TRACE(mode);
    const int w = ouster_mode_columns(mode);
    const drivers::OusterMetadata md = metadata_for(mode);
    const auto packets = simulate(mode, 0.0, *world, trajectory, mount, 0.5);
    ASSERT_EQ(packets.size(), static_cast<std::size_t>(5 * w / 16));
    const auto format = drivers::OusterPacketFormat::from_metadata(md);
    ASSERT_TRUE(format.ok());
    EXPECT_EQ(packets[0].bytes.size(), 24832U);  // protocols.md §2.3: 128 single-return pixels
    std::uint64_t previous_ts = 0;
    for (std::size_t k = 0; k < packets.size(); ++k) {
      const auto header = format->parse_header(packets[k].bytes);
      ASSERT_TRUE(header.ok());
      const std::size_t frame = k * 16 / static_cast<std::size_t>(w);
      EXPECT_EQ(header->frame_id, frame);
      EXPECT_EQ(header->init_id, md.initialization_id);
      for (int c = 0; c < 16; ++c) {
        const auto col = format->column_header(packets[k].bytes, c);
        const int m = static_cast<int>((k * 16 + static_cast<std::size_t>(c)) % static_cast<std::size_t>(w));
        EXPECT_EQ(col.measurement_id, m);
        EXPECT_TRUE(col.valid());
        const double expected_ns = static_cast<double>(kStart.ns()) + 1e8 * static_cast<double>(frame) +
                                   1e8 * static_cast<double>(m) / static_cast<double>(w);
        EXPECT_NEAR(static_cast<double>(col.timestamp_ns), expected_ns, 1.0);
        EXPECT_GT(col.timestamp_ns, previous_ts);
        previous_ts = col.timestamp_ns;
        // No return anywhere in an empty world.
        EXPECT_EQ(drivers::OusterPacketFormat::field_value(packets[k].bytes, format->pixel_offset(c, 64),
                                                           *format->layout(drivers::OusterField::kRange)),
                  0U);
      }
      // Received once its last column period is over.
      EXPECT_NEAR(static_cast<double>(packets[k].receive_time.ns()), static_cast<double>(previous_ts) + 1e8 / w, 1.0);
    }
    const auto scans = decode(md, packets);
    ASSERT_EQ(scans.size(), 5U);
    for (std::size_t f = 0; f < scans.size(); ++f) {
      EXPECT_EQ(scans[f].frame_id, f);
      EXPECT_TRUE(scans[f].complete(0, w - 1));
    }
  }
}

TEST(OusterSimulator, ImuPacketsDecodeToGravityAtRestAndTheYawRateWhenTurning) {
  auto world = std::make_shared<World>();
  world->commit();
  RobotOptions robot = static_robot();
  robot.turn_rate_deg_s = 30.0;
  robot.path.push_back(PathStep{std::nullopt, 0.3, 0.5});                 // stand still 0.5 s
  robot.path.push_back(PathStep{Eigen::Vector2d(0.0, -5.0), 0.3, 0.0});   // then turn right on the spot
  const Trajectory trajectory(*world, robot, 1.5, 1);
  daemon::SourceOptions source;
  source.T_base_sensor = Rigid3d(Eigen::Vector3d(0.1, 0.0, 0.6), Eigen::Quaterniond::Identity());
  const drivers::OusterMetadata md = metadata_for("1024x10");
  OusterImuSimulator sim(md, trajectory, MountModel(source), 4, kStart, 1.5, 3);
  std::vector<drivers::OusterImuMeasurement> samples;
  const EmitFn emit = [&](Time t, std::uint16_t stream, std::span<const std::byte> bytes) {
    EXPECT_EQ(stream, 4U);
    const auto m = drivers::decode_ouster_legacy_imu_packet(bytes);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(static_cast<std::int64_t>(m->timestamp_ns), t.ns());
    samples.push_back(*m);
  };
  while (sim.next_time() != Time::max()) sim.emit_next(emit);
  ASSERT_EQ(samples.size(), 150U);  // 100 Hz
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(static_cast<std::int64_t>(samples[k].timestamp_ns),
              kStart.ns() + static_cast<std::int64_t>(k) * 10'000'000);
  }
  // At rest: +1 g up, no rotation (noise: 1 mg, 0.1 deg/s per sample at 100 Hz).
  for (std::size_t k = 5; k < 45; ++k) {
    EXPECT_NEAR(samples[k].acceleration_m_s2[2], 9.80665, 0.05);
    EXPECT_NEAR(samples[k].acceleration_m_s2[0], 0.0, 0.05);
    EXPECT_NEAR(samples[k].angular_velocity_rad_s[2], 0.0, 0.01);
  }
  // Turning right (clockwise seen from above) at 30 deg/s once the turn is under way.
  double yaw_rate = 0.0;
  for (std::size_t k = 100; k < 140; ++k) yaw_rate += samples[k].angular_velocity_rad_s[2] / 40.0;
  EXPECT_NEAR(yaw_rate, -30.0 * std::numbers::pi / 180.0, 0.02);
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(OusterSimulator, ShippedMetadataFilesAreTheSimulatorsAndDescribeAnOs0_128) {
  const std::filesystem::path dir = std::filesystem::path(CAIRN_SOURCE_DIR) / "config/ouster";
  for (const std::string mode : {"1024x10", "2048x10"}) {
    SCOPED_TRACE(mode);
    const std::string text = read_text(dir / ("sim-os0-128-" + mode + ".json"));
    EXPECT_EQ(text, os0_128_metadata_json(mode)) << "regenerate with cairn-sim --print-ouster-metadata " << mode;
    const drivers::OusterMetadata md = drivers::load_ouster_metadata(dir / ("sim-os0-128-" + mode + ".json"));
    EXPECT_EQ(md.columns_per_frame, ouster_mode_columns(mode));
    EXPECT_EQ(md.pixels_per_column, 128);
    EXPECT_NEAR(md.beam_altitude_angles_deg.front() - md.beam_altitude_angles_deg.back(), 90.0, 1e-9);
    EXPECT_NEAR(md.beam_to_lidar_transform[3], 27.67, 1e-12);
    EXPECT_EQ(md.pixel_shift_by_row[0], mode == "1024x10" ? 12 : 24);
    EXPECT_NO_THROW(check_ouster_metadata(md, mode));
    EXPECT_THROW(check_ouster_metadata(md, mode == "1024x10" ? "2048x10" : "1024x10"), std::runtime_error);
  }
}

std::filesystem::path write_scenario(const std::string& name, const std::string& sensors) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("cairn_ouster_test_" + std::to_string(::getpid()) + "_" + name + ".yaml");
  std::ofstream out(file);
  out << "profile: " << (std::filesystem::path(CAIRN_SOURCE_DIR) / "config/profiles/sim-ouster.yaml").string()
      << "\nrobot:\n  start_m: [0, 0]\nsensors:\n" << sensors;
  return file;
}

TEST(OusterSimulator, ScenarioLidarKeySelectsTheOusterAndStaysStrict) {
  const auto good = write_scenario("good", "  lidar: {type: ouster_os0_128, mode: 1024x10, range_noise_m: 0}\n");
  const Scenario s = load_scenario(good);
  EXPECT_TRUE(s.ouster.enabled);
  EXPECT_FALSE(s.vlp16.enabled);
  EXPECT_EQ(s.ouster.mode, "1024x10");
  EXPECT_EQ(s.ouster.range_noise_m, 0.0);
  SimulationOptions options;
  options.duration_s = 0.1;
  Simulation sim(s, options);
  EXPECT_EQ(sim.device_names().size(), 1U);
  EXPECT_EQ(sim.ouster_metadata_path().filename(), "sim-os0-128-1024x10.json");
  std::filesystem::remove(good);
  const auto vlp16 = write_scenario("vlp16", "  lidar: {type: vlp16, rpm: 1200}\n");
  const Scenario v = load_scenario(vlp16);
  EXPECT_TRUE(v.vlp16.enabled);
  EXPECT_FALSE(v.ouster.enabled);
  EXPECT_EQ(v.vlp16.rpm, 1200.0);
  std::filesystem::remove(vlp16);

  for (const std::string bad : {"  lidar: {type: ouster_os0_128, beams: 64}\n", "  lidar: {type: ouster_os1_64}\n",
                                "  lidar: {type: ouster_os0_128, mode: 512x20}\n",
                                "  lidar: {type: ouster_os0_128}\n  vlp16: {}\n"}) {
    SCOPED_TRACE(bad);
    const auto file = write_scenario("bad", bad);
    EXPECT_THROW((void)load_scenario(file), ConfigError);
    std::filesystem::remove(file);
  }
  // A mode that does not match the profile's metadata file stops the run.
  const auto mismatch = write_scenario("mismatch", "  lidar: {type: ouster_os0_128, mode: 2048x10}\n");
  const Scenario m = load_scenario(mismatch);
  EXPECT_THROW({ Simulation rejected(m, options); }, std::runtime_error);
  std::filesystem::remove(mismatch);
}

}  // namespace
}  // namespace cairn::sim
