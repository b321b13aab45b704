// The simulated VLP-16 packets decode with cairn's VelodynePacketDecoder onto the simulated geometry,
// with the firing timing of protocols.md §1.5.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/trajectory.h"
#include "cairn/sim/vlp16_simulator.h"

namespace cairn::sim {
namespace {

constexpr double kWallX = 5.0;
constexpr double kNoise = 0.01;

struct Packet {
  Time receive_time;
  std::vector<std::byte> bytes;
};

std::vector<Packet> simulate(const World& world, const Trajectory& trajectory, const MountModel& mount,
                             double duration_s, double rpm) {
  Vlp16Options options;
  options.enabled = true;
  options.rpm = rpm;
  options.range_noise_m = kNoise;
  Vlp16Simulator sim(options, world, trajectory, mount, Vlp16Streams{0, 1}, Time::from_seconds(100.0),
                     duration_s, 7);
  std::vector<Packet> packets;
  const EmitFn emit = [&](Time t, std::uint16_t, std::span<const std::byte> bytes) {
    packets.push_back({t, {bytes.begin(), bytes.end()}});
  };
  while (sim.next_time() != Time::max()) sim.emit_next(emit);
  return packets;
}

std::shared_ptr<World> wall_world() {
  auto world = std::make_shared<World>();
  TriangleMesh wall = make_box_mesh(Eigen::Vector3d(0.2, 40.0, 40.0));
  wall.transform(Rigid3d(Eigen::Vector3d(kWallX + 0.1, 0.0, 0.0), Eigen::Quaterniond::Identity()));
  world->add_mesh(wall, 0);
  world->commit();
  return world;
}

RobotOptions static_robot() {
  RobotOptions robot;
  robot.start_m = Eigen::Vector2d(0.0, 0.0);
  robot.start_z_m = 0.0;
  robot.base_height_m = 0.5;
  return robot;
}

// Decodes every packet and checks each point in the world frame, using the pose at the point's own
// firing time (packet start + decoder time offset): tolerates 5 sigma of noise plus quantization.
void expect_points_on_wall(const std::vector<Packet>& packets, const Trajectory& trajectory, const MountModel& mount,
                           std::size_t min_points) {
  const drivers::VelodynePacketDecoder decoder(drivers::VelodyneCalibration::builtin(drivers::VelodyneModel::kVlp16));
  std::vector<drivers::VelodynePoint> points;
  std::size_t checked = 0;
  double worst = 0.0;
  for (const Packet& p : packets) {
    if (p.bytes.size() != 1206) continue;
    points.clear();
    ASSERT_TRUE(decoder.decode(p.bytes, drivers::VelodyneReturnSelection::kAll, points).ok());
    const std::int64_t first_firing_ns = (p.receive_time - Time::from_seconds(100.0)).ns() - Vlp16Simulator::kPacketNs;
    for (const drivers::VelodynePoint& q : points) {
      const double t = static_cast<double>(first_firing_ns + q.time_offset_ns) * 1e-9;
      const Rigid3d T = trajectory.pose(t) * mount.T_base_sensor(t);
      const Eigen::Vector3d w = T * Eigen::Vector3d(q.x, q.y, q.z);
      worst = std::max(worst, std::abs(w.x() - kWallX));
      ++checked;
    }
  }
  EXPECT_GE(checked, min_points);
  EXPECT_LT(worst, 5.0 * kNoise + 0.004) << "over " << checked << " points";
}

TEST(Vlp16Simulator, StaticSensorPointsLieOnAFlatWallWithinTheNoise) {
  const auto world = wall_world();
  const Trajectory trajectory(*world, static_robot(), 0.2, 1);
  daemon::SourceOptions source;
  const MountModel mount(source);
  const auto packets = simulate(*world, trajectory, mount, 0.2, 600.0);
  expect_points_on_wall(packets, trajectory, mount, 10000);
}

TEST(Vlp16Simulator, SpinningTiltedMountPointsLieOnTheWallAtTheirFiringTimes) {
  const auto world = wall_world();
  const Trajectory trajectory(*world, static_robot(), 0.5, 1);
  daemon::SourceOptions source;
  source.T_base_sensor = Rigid3d::from_translation_rpy(Eigen::Vector3d(0.1, 0.0, 0.6), 0.0, M_PI / 4.0, 0.0);
  daemon::ActuatedMountOptions actuated;
  actuated.nominal_rate_hz = 2.0;  // fast, so a wrong per-point time shows as a displaced point
  actuated.T_base_actuator = Rigid3d(Eigen::Vector3d(0.1, 0.0, 0.5), Eigen::Quaterniond::Identity());
  source.actuated_mount = actuated;
  const MountModel mount(source);
  const auto packets = simulate(*world, trajectory, mount, 0.5, 1200.0);
  expect_points_on_wall(packets, trajectory, mount, 10000);
}

TEST(Vlp16Simulator, PacketsFollowTheFiringTimingOfProtocolsMd) {
  auto world = std::make_shared<World>();
  world->commit();
  const Trajectory trajectory(*world, static_robot(), 1.0, 1);
  const MountModel mount(daemon::SourceOptions{});
  const auto packets = simulate(*world, trajectory, mount, 1.0, 600.0);
  std::vector<const Packet*> data;
  std::size_t position = 0;
  for (const Packet& p : packets) {
    if (p.bytes.size() == 1206) data.push_back(&p);
    if (p.bytes.size() == 512) ++position;
  }
  // 1 s / (24 × 55.296 µs) = 753.5 packets, one position packet per second.
  EXPECT_EQ(data.size(), 754U);
  EXPECT_EQ(position, 1U);
  auto u32 = [](const std::vector<std::byte>& b, std::size_t at) {
    return std::to_integer<std::uint32_t>(b[at]) | std::to_integer<std::uint32_t>(b[at + 1]) << 8 |
           std::to_integer<std::uint32_t>(b[at + 2]) << 16 | std::to_integer<std::uint32_t>(b[at + 3]) << 24;
  };
  auto u16 = [](const std::vector<std::byte>& b, std::size_t at) {
    return std::to_integer<std::uint32_t>(b[at]) | std::to_integer<std::uint32_t>(b[at + 1]) << 8;
  };
  for (std::size_t n = 0; n < data.size(); ++n) {
    const std::vector<std::byte>& b = data[n]->bytes;
    // Timestamp: µs past the hour of the first firing, firing n·24 at 55.296 µs · 24n after t = 0.
    const std::int64_t first_ns = 100'000'000'000LL + static_cast<std::int64_t>(n) * 24 * 55296;
    EXPECT_EQ(u32(b, 1200), static_cast<std::uint32_t>((first_ns / 1000) % 3'600'000'000LL)) << "packet " << n;
    EXPECT_EQ(std::to_integer<int>(b[1204]), 0x37);
    EXPECT_EQ(std::to_integer<int>(b[1205]), 0x22);
    // Block azimuths advance by 600 rpm × 110.592 µs = 0.398° per block (0.01° quantization).
    for (std::size_t blk = 0; blk < 12; ++blk) {
      const double t_s = static_cast<double>(n * 24 + 2 * blk) * 55.296e-6;
      const double expected = std::fmod(3600.0 * t_s, 360.0) * 100.0;
      const double got = u16(b, 100 * blk + 2);
      double d = std::abs(got - expected);
      d = std::min(d, 36000.0 - d);
      EXPECT_LE(d, 0.51) << "packet " << n << " block " << blk;
    }
    // Received when the packet's last firing sequence has ended.
    EXPECT_EQ((data[n]->receive_time - Time::from_seconds(100.0)).ns(),
              static_cast<std::int64_t>(n + 1) * 24 * 55296);
  }
}

TEST(Vlp16Simulator, DecodedPointTimesAreTheFiringSlotTimes) {
  const auto world = wall_world();
  const Trajectory trajectory(*world, static_robot(), 0.05, 1);
  const MountModel mount(daemon::SourceOptions{});
  const auto packets = simulate(*world, trajectory, mount, 0.05, 600.0);
  const drivers::VelodynePacketDecoder decoder(drivers::VelodyneCalibration::builtin(drivers::VelodyneModel::kVlp16));
  std::vector<drivers::VelodynePoint> points;
  std::size_t checked = 0;
  for (const Packet& p : packets) {
    if (p.bytes.size() != 1206) continue;
    points.clear();
    ASSERT_TRUE(decoder.decode(p.bytes, drivers::VelodyneReturnSelection::kAll, points).ok());
    for (const auto& q : points) {
      // 55.296 µs per firing sequence, 2.304 µs per laser (§1.5): offsets are sequence·55296 + laser·2304 ns
      // with a laser-id-consistent remainder.
      const std::int64_t sequence = q.time_offset_ns / 55296;
      const std::int64_t within = q.time_offset_ns - sequence * 55296;
      EXPECT_LT(sequence, 24);
      EXPECT_EQ(within, 2304 * static_cast<std::int64_t>(q.laser_id));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000U);
}

}  // namespace
}  // namespace cairn::sim
