// A VLP-16 tilted 45° on an actuator spinning at 0.5 Hz (the vlp16-tilted-spinning mount) in a closed
// box room: packets are synthesised by ray casting from the true sensor pose at every firing's time
// (the pose rotated about the spin axis line by the true angle, built independently of the
// assembler's transform chain), decoded, and assembled from index pulses. Every assembled point must
// lie on a wall, the floor or the ceiling in the base frame within 2 cm, for half- and full-turn
// sweeps, with a missed index pulse and with pulse jitter; the static mount (θ ignored) must not.
// Also: ActuatorAngleModel pulse/encoder behaviour.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>

#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/drivers/velodyne/actuator_angle_model.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/vlp16_packet_encoder.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"

namespace cairn::drivers {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

struct Scene {
  Vlp16RoomGeneratorOptions room;
  Eigen::Vector3d world_from_base{3.0, 2.5, 0.3};  // the robot stands still; base axes = world axes
  Rigid3d base_from_actuator = Rigid3d::from_translation_rpy({0.10, 0.0, 0.45}, 0, 0, 0);
  Rigid3d base_from_sensor0 = Rigid3d::from_translation_rpy({0.10, 0.0, 0.55}, 0, 45.0 * kDeg, 0);
  double actuator_rate_hz = 0.5;
  Time t0 = Time::from_seconds(1000.0);  // first index pulse; θ(t0) = 0
  double lidar_rpm = 600.0;

  Scene() {
    room.boxes.clear();
    room.pillars.clear();
  }

  double true_angle(Time t) const { return 2.0 * kPi * actuator_rate_hz * (t - t0).to_seconds(); }

  // Sensor pose in the world at time t: the θ = 0 pose rotated about the spin axis line (through the
  // actuator origin along its z axis) by the true angle.
  void sensor_pose(Time t, Eigen::Vector3d& origin, Eigen::Matrix3d& rotation) const {
    const Eigen::Vector3d c = base_from_actuator.translation();
    const Eigen::Vector3d axis = base_from_actuator.rotation() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d spin = Eigen::AngleAxisd(true_angle(t), axis).toRotationMatrix();
    origin = world_from_base + c + spin * (base_from_sensor0.translation() - c);
    rotation = spin * base_from_sensor0.rotation().toRotationMatrix();
  }
};

struct Packet {
  Time time;
  std::vector<VelodynePoint> points;
};

// Synthesises `duration_s` of VLP-16 packets starting at scene.t0 + 1 ms.
std::vector<Packet> synthesise(const Scene& scene, double duration_s) {
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<Packet> out;
  const double deg_per_ns = scene.lidar_rpm / 60.0 * 360.0 * 1e-9;
  const Time start = scene.t0 + Duration::milliseconds(1);
  const auto count = static_cast<std::size_t>(duration_s * 1e9 / Vlp16RoomGenerator::kPacketPeriodNs);
  std::array<std::byte, 1206> bytes{};
  std::vector<VelodynePoint> near, far;
  for (std::size_t i = 0; i < count; ++i) {
    const Time tp = start + Duration::nanoseconds(static_cast<std::int64_t>(i) * Vlp16RoomGenerator::kPacketPeriodNs);
    Vlp16PacketContents c;
    c.timestamp_us_past_hour = static_cast<std::uint32_t>((tp.ns() / 1000) % 3'600'000'000LL);
    for (std::size_t b = 0; b < 12; ++b) {
      const double az = std::fmod(static_cast<double>((tp - start).ns() + static_cast<std::int64_t>(b) * 110592) *
                                      deg_per_ns,
                                  360.0);
      c.block_azimuth_centideg[b] = static_cast<std::uint16_t>(std::lround(az * 100.0) % 36000);
    }
    // Beam geometry as the decoder reconstructs it: decode the packet at 10 m and 20 m.
    for (auto& f : c.firings) f.range_m.fill(10.0F);
    Vlp16PacketEncoder::encode(c, bytes);
    near.clear();
    if (!decoder.decode(bytes, VelodyneReturnSelection::kAll, near).ok()) {
      ADD_FAILURE() << "decode failed";
      return out;
    }
    for (auto& f : c.firings) f.range_m.fill(20.0F);
    Vlp16PacketEncoder::encode(c, bytes);
    far.clear();
    if (!decoder.decode(bytes, VelodyneReturnSelection::kAll, far).ok()) {
      ADD_FAILURE() << "decode failed";
      return out;
    }
    if (near.size() != 384 || far.size() != 384) {
      ADD_FAILURE() << "expected 384 points per packet";
      return out;
    }
    for (std::size_t s = 0; s < 384; ++s) {
      const Eigen::Vector3d p10(near[s].x, near[s].y, near[s].z), p20(far[s].x, far[s].y, far[s].z);
      const Eigen::Vector3d u = (p20 - p10) / 10.0;
      const Eigen::Vector3d o = p10 - 10.0 * u;
      Eigen::Vector3d origin;
      Eigen::Matrix3d rotation;
      scene.sensor_pose(tp + Duration::nanoseconds(near[s].time_offset_ns), origin, rotation);
      const auto d = Vlp16RoomGenerator::cast_ray(scene.room, origin + rotation * o, (rotation * u).normalized());
      const std::size_t block = s / 32, slot = s % 32;
      c.firings[2 * block + slot / 16].range_m[slot % 16] = d ? static_cast<float>(*d / u.norm()) : 0.0F;
    }
    Vlp16PacketEncoder::encode(c, bytes);
    Packet p{tp, {}};
    if (!decoder.decode(bytes, VelodyneReturnSelection::kAll, p.points).ok()) {
      ADD_FAILURE() << "decode failed";
      return out;
    }
    out.push_back(std::move(p));
  }
  return out;
}

// Distance of a world point to the nearest room surface, or a large value outside the room.
double surface_error(const Scene& scene, const Eigen::Vector3d& w) {
  const Eigen::Vector3d& size = scene.room.room_size_m;
  double e = 1e9;
  for (int k = 0; k < 3; ++k) e = std::min({e, std::abs(w[k]), std::abs(w[k] - size[k])});
  for (int k = 0; k < 3; ++k) {
    if (w[k] < -0.05 || w[k] > size[k] + 0.05) return 1e9;
  }
  return e;
}

struct RunResult {
  std::vector<ActuatedSweepStats> sweeps;
  std::size_t points = 0;
  std::size_t bad_points = 0;    // > 2 cm off a surface
  double worst_error_m = 0;
  std::array<std::size_t, 6> per_surface{};  // floor, ceiling, x=0, x=L, y=0, y=W (full sweeps)
  std::uint64_t missed_pulses = 0;
};

RunResult run(const Scene& scene, const std::vector<Packet>& packets, double sweep_turns,
              const std::vector<Time>& pulses) {
  ActuatorAngleModelOptions mo;
  mo.nominal_rate_hz = 0.5;
  ActuatorAngleModel model(mo);
  ActuatedSweepAssemblerOptions ao;
  ao.base_from_actuator = scene.base_from_actuator;
  ao.base_from_sensor_at_zero = scene.base_from_sensor0;
  ao.sweep_turns = sweep_turns;
  ActuatedSweepAssembler assembler(ao);
  RunResult r;
  const auto on_sweep = [&](const PointCloud& cloud, const ActuatedSweepStats& s) {
    EXPECT_EQ(cloud.frame_id, "base_link");
    EXPECT_EQ(cloud.size(), s.points);
    r.sweeps.push_back(s);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d w = scene.world_from_base + cloud.positions()[i].cast<double>();
      const double e = surface_error(scene, w);
      ++r.points;
      r.worst_error_m = std::max(r.worst_error_m, e);
      if (e > 0.02) ++r.bad_points;
      if (!s.partial && e <= 0.02) {
        const Eigen::Vector3d& size = scene.room.room_size_m;
        const std::array<double, 6> d = {std::abs(w.z()), std::abs(w.z() - size.z()), std::abs(w.x()),
                                         std::abs(w.x() - size.x()), std::abs(w.y()), std::abs(w.y() - size.y())};
        ++r.per_surface[static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin())];
      }
    }
  };
  std::size_t next_pulse = 0;
  for (const Packet& p : packets) {
    while (next_pulse < pulses.size() && pulses[next_pulse] <= p.time) {
      (void)model.add_index_pulse(pulses[next_pulse++]);
      assembler.update(model, on_sweep);
    }
    assembler.add_packet(p.time, p.points, model, on_sweep);
  }
  while (next_pulse < pulses.size()) (void)model.add_index_pulse(pulses[next_pulse++]);
  assembler.flush(model, on_sweep);
  EXPECT_EQ(assembler.dropped_without_angle(), 0U);
  r.missed_pulses = model.stats().missed_pulses;
  return r;
}

std::vector<Time> index_pulses(const Scene& scene, int n, const std::vector<double>& jitter_ms = {}) {
  std::vector<Time> out;
  for (int k = 0; k < n; ++k) {
    const double j = jitter_ms.empty() ? 0.0 : jitter_ms[static_cast<std::size_t>(k) % jitter_ms.size()];
    out.push_back(scene.t0 + Duration::seconds(k / scene.actuator_rate_hz + j * 1e-3));
  }
  return out;
}

class TiltedSpinningVlp16 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene();
    packets_ = new std::vector<Packet>(synthesise(*scene_, 4.2));
  }
  static void TearDownTestSuite() {
    delete packets_;
    delete scene_;
  }
  static Scene* scene_;
  static std::vector<Packet>* packets_;
};
Scene* TiltedSpinningVlp16::scene_ = nullptr;
std::vector<Packet>* TiltedSpinningVlp16::packets_ = nullptr;

void expect_full_sweeps_on_the_room(const RunResult& r, double sweep_turns, std::size_t expected_full) {
  EXPECT_GT(r.points, 1'000'000U);
  EXPECT_EQ(r.bad_points, 0U) << "worst error " << r.worst_error_m << " m";
  std::size_t full = 0;
  for (const ActuatedSweepStats& s : r.sweeps) {
    if (s.partial) continue;
    ++full;
    // A full sweep spans its whole angle range (minus the last firing step).
    EXPECT_NEAR(s.last_angle_rad - s.first_angle_rad, 2 * kPi * sweep_turns, 0.01) << "sweep " << s.sweep_index;
    EXPECT_NEAR(s.first_angle_rad, 2 * kPi * sweep_turns * static_cast<double>(s.sweep_index), 0.01);
  }
  EXPECT_EQ(full, expected_full);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_GT(r.per_surface[k], 1000U) << "surface " << k;
}

TEST_F(TiltedSpinningVlp16, HalfTurnSweepsPutEveryPointOnTheRoomSurfaces) {
  const RunResult r = run(*scene_, *packets_, 0.5, index_pulses(*scene_, 4));
  expect_full_sweeps_on_the_room(r, 0.5, 4);  // 4.2 s at 0.5 Hz: θ from 0 to 2.1 turns → 4 full halves + partial
  EXPECT_EQ(r.missed_pulses, 0U);
}

TEST_F(TiltedSpinningVlp16, FullTurnSweepsPutEveryPointOnTheRoomSurfaces) {
  const RunResult r = run(*scene_, *packets_, 1.0, index_pulses(*scene_, 4));
  expect_full_sweeps_on_the_room(r, 1.0, 2);
}

TEST_F(TiltedSpinningVlp16, MissedIndexPulseKeepsThePointsOnTheSurfaces) {
  std::vector<Time> pulses = index_pulses(*scene_, 4);
  pulses.erase(pulses.begin() + 1);  // the pulse at t0 + 2 s never arrives
  const RunResult r = run(*scene_, *packets_, 0.5, pulses);
  EXPECT_EQ(r.missed_pulses, 1U);
  expect_full_sweeps_on_the_room(r, 0.5, 4);
}

TEST_F(TiltedSpinningVlp16, IndexPulseJitterStaysWithinTolerance) {
  // ±0.2 ms jitter → ≤ 2π·0.4 ms / 2 s ≈ 1.3 mrad between pulses, < 1.1 cm at the far corner.
  const RunResult r = run(*scene_, *packets_, 0.5, index_pulses(*scene_, 4, {0.0, 0.2, -0.2, 0.1}));
  expect_full_sweeps_on_the_room(r, 0.5, 4);
}

TEST_F(TiltedSpinningVlp16, IgnoringTheActuatorAngleMisplacesMostPoints) {
  // Negative control: the same points with the θ = 0 mount must fail the surface check. (A spin about
  // the vertical axis keeps floor and ceiling points at their height, so only about half fail.)
  std::size_t bad = 0, total = 0;
  for (const Packet& p : *packets_) {
    for (const VelodynePoint& v : p.points) {
      const Eigen::Vector3d b = scene_->base_from_sensor0 * Eigen::Vector3d(v.x, v.y, v.z);
      bad += surface_error(*scene_, scene_->world_from_base + b) > 0.02 ? 1 : 0;
      ++total;
    }
  }
  EXPECT_GT(static_cast<double>(bad), 0.3 * static_cast<double>(total));
}

TEST(ActuatedSweepAssembler, MountTransformFollowsTheConfigConvention) {
  // T_base_sensor(θ) = T_base_actuator · Rz(θ) · T_base_actuator⁻¹ · T_base_sensor(0).
  const Rigid3d ba = Rigid3d::from_translation_rpy({0.1, 0.0, 0.45}, 0, 0, 0);
  const Rigid3d bs0 = Rigid3d::from_translation_rpy({0.2, 0.0, 0.55}, 0, 45.0 * kDeg, 0);
  const Rigid3d at_half = ActuatedSweepAssembler::base_from_sensor(ba, bs0, kPi);
  // Half a turn about the vertical axis through (0.1, 0, ·): x 0.2 → 0.0, z unchanged.
  EXPECT_NEAR(at_half.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(at_half.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(at_half.translation().z(), 0.55, 1e-12);
  // The sensor's x axis (tilted 45° down, forward) now points backwards and down.
  const Eigen::Vector3d x_axis = at_half.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_axis.x(), -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(x_axis.z(), -std::sqrt(0.5), 1e-12);
  ActuatedSweepAssemblerOptions quarter;
  quarter.sweep_turns = 0.25;
  EXPECT_THROW(ActuatedSweepAssembler{quarter}, std::invalid_argument);
}

TEST(ActuatorAngleModel, InterpolatesBetweenPulsesAndCountsAMissedOne) {
  ActuatorAngleModel m;  // 0.5 Hz nominal
  EXPECT_FALSE(m.angle_at(Time::from_seconds(10)).has_value());
  ASSERT_TRUE(m.add_index_pulse(Time::from_seconds(10)).ok());
  ASSERT_TRUE(m.add_index_pulse(Time::from_seconds(12.1)).ok());  // a bit slow: 2.1 s per turn
  const auto mid = m.angle_at(Time::from_seconds(11.05));
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(mid->angle_rad, kPi, 1e-9);
  EXPECT_FALSE(mid->extrapolated);
  EXPECT_NEAR(m.period_s(), 2.1, 1e-9);
  ASSERT_TRUE(m.add_index_pulse(Time::from_seconds(16.3)).ok());  // 4.2 s: one pulse missed
  EXPECT_EQ(m.stats().missed_pulses, 1U);
  EXPECT_NEAR(m.angle_at(Time::from_seconds(16.3))->angle_rad, 6 * kPi, 1e-9);
  EXPECT_NEAR(m.angle_at(Time::from_seconds(14.2))->angle_rad, 4 * kPi, 1e-9);
  // Extrapolation with the last rate, flagged, and bounded.
  const auto ahead = m.angle_at(Time::from_seconds(17.35));
  ASSERT_TRUE(ahead.has_value());
  EXPECT_TRUE(ahead->extrapolated);
  EXPECT_NEAR(ahead->angle_rad, 7 * kPi, 1e-9);
  EXPECT_FALSE(m.angle_at(Time::from_seconds(30)).has_value());
}

TEST(ActuatorAngleModel, RejectsBouncesOffPeriodAndOutOfOrderPulses) {
  ActuatorAngleModel m;
  ASSERT_TRUE(m.add_index_pulse(Time::from_seconds(1)).ok());
  EXPECT_FALSE(m.add_index_pulse(Time::from_seconds(1.002)).ok());  // contact bounce
  EXPECT_FALSE(m.add_index_pulse(Time::from_seconds(0.5)).ok());    // out of order
  EXPECT_FALSE(m.add_index_pulse(Time::from_seconds(4.0)).ok());    // 1.5 turns: not a whole number
  ASSERT_TRUE(m.add_index_pulse(Time::from_seconds(3.01)).ok());
  EXPECT_EQ(m.stats().pulses_rejected, 3U);
  EXPECT_EQ(m.stats().pulses_accepted, 2U);
  EXPECT_NEAR(m.angle_at(Time::from_seconds(3.01))->angle_rad, 2 * kPi, 1e-12);
}

TEST(ActuatorAngleModel, UnwrapsEncoderSamples) {
  ActuatorAngleModel m;
  // 0.5 Hz encoder wrapped to [0, 2π), sampled at 100 Hz.
  for (int i = 0; i <= 400; ++i) {
    const double truth = kPi * 0.01 * i;
    ASSERT_TRUE(m.add_encoder_sample(Time::from_seconds(0.01 * i), std::fmod(truth, 2 * kPi)).ok());
  }
  EXPECT_NEAR(m.angle_at(Time::from_seconds(3.005))->angle_rad, kPi * 3.005, 1e-9);
  EXPECT_NEAR(m.period_s(), 2.0, 1e-6);
  EXPECT_FALSE(m.add_encoder_sample(Time::from_seconds(1.0), 0.0).ok());  // not after the last sample
  EXPECT_FALSE(m.add_encoder_sample(Time::from_seconds(5.0), std::nan("")).ok());
}

}  // namespace
}  // namespace cairn::drivers
