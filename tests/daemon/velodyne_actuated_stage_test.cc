// The Velodyne decoder stage with an actuated tilted mount: synthetic VLP-16 packets (room generator)
// go through the stage exactly as in cairnd; the sweeps it hands to mapping are in the base frame,
// one per half actuator turn, and cover the tilted lidar's vertical field.

#include <atomic>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/actuator_angle_feed.h"
#include "cairn/daemon/velodyne_stage.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"

namespace cairn::daemon {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SourceOptions tilted_vlp16(const std::string& angle_source) {
  SourceOptions s;
  s.name = "vlp16";
  s.device = DeviceKind::kVelodyneVlp16;
  s.T_base_sensor = Rigid3d::from_translation_rpy(Eigen::Vector3d(0.10, 0.0, 0.55), 0.0, 45.0 * kDeg, 0.0);
  ActuatedMountOptions mount;
  mount.tilt_deg = 45.0;
  mount.nominal_rate_hz = 2.0;  // fast, to keep the test short: a half turn is 0.25 s
  mount.angle_source = angle_source;
  mount.index_source = angle_source == "constant_speed" ? "" : "actuator_index";
  mount.sweep_turns = 0.5;
  mount.T_base_actuator = Rigid3d::from_translation_rpy(Eigen::Vector3d(0.10, 0.0, 0.45), 0.0, 0.0, 0.0);
  s.actuated_mount = mount;
  s.lidar = LidarOptions{};
  s.lidar->min_range_m = 0.4;
  return s;
}

struct SweepSummary {
  std::size_t points = 0;
  double min_elevation_deg = 90.0;
  double max_elevation_deg = -90.0;
};

struct Harness {
  explicit Harness(const SourceOptions& options, ActuatorAngleFeed* feed = nullptr)
      : source(options),
        pool("vlp16", 64, 1536),
        input("vlp16->decode", 32, QueueOverflowPolicy::kNeverDrop),
        sweeps(4,
               [] {
                 LidarSweep s;
                 s.cloud.reserve(400000);
                 return s;
               }),
        output("sweeps->mapping", 4, QueueOverflowPolicy::kNeverDrop),
        stage(source, 0, input, pool, sweeps, output, /*back_pressure=*/true, stop, feed) {}

  // One packet through the stage (lockstep style), then every finished sweep summarised.
  void feed_packet(Time receive_time, std::span<const std::byte> payload) {
    const std::uint32_t handle = *pool.acquire();
    PacketSlot& slot = pool.slot(handle);
    std::memcpy(slot.data, payload.data(), payload.size());
    slot.size = static_cast<std::uint32_t>(payload.size());
    slot.receive_time = receive_time;
    slot.enqueue_time = monotonic_now();
    pool.publish(handle, 1);
    ASSERT_TRUE(input.push_blocking(handle, stop));
    while (stage.poll_once(metrics)) {
    }
    collect();
  }

  // End of stream, as cairnd's shutdown does it.
  void finish() {
    stage.finish();
    collect();
  }

  // Every sweep handed to mapping so far, summarised.
  void collect() {
    while (const auto s = output.pop()) {
      const LidarSweep& sweep = sweeps[*s];
      SweepSummary summary;
      summary.points = sweep.cloud.size();
      EXPECT_TRUE(sweep.T_base_sensor.translation().isZero()) << "actuated sweeps are already in the base frame";
      const Eigen::Vector3f origin(0.10F, 0.0F, 0.55F);  // the sensor sits on the spin axis
      for (const Eigen::Vector3f& p : sweep.cloud.positions()) {
        const Eigen::Vector3f d = p - origin;
        const double elevation = std::atan2(d.z(), std::hypot(d.x(), d.y())) / kDeg;
        summary.min_elevation_deg = std::min(summary.min_elevation_deg, elevation);
        summary.max_elevation_deg = std::max(summary.max_elevation_deg, elevation);
      }
      summaries.push_back(summary);
      sweeps.release(*s);
      output.complete();
    }
  }

  std::atomic<bool> stop{false};
  SourceOptions source;  // the stage keeps a reference: it must outlive it
  PacketPool pool;
  BoundedQueue input;
  ObjectPool<LidarSweep> sweeps;
  BoundedQueue output;
  StageMetrics metrics{"decode.vlp16"};
  VelodyneStage stage;
  std::vector<SweepSummary> summaries;
};

drivers::Vlp16RoomGeneratorOptions room(double seconds) {
  drivers::Vlp16RoomGeneratorOptions o;
  o.duration_s = seconds;
  o.position_packets = false;
  return o;
}

// Points the stage keeps per second of data: every data packet keeps about the same number in a closed room.
double kept_points_per_second(const LidarStageStats& s) {
  return static_cast<double>(s.points_kept) / static_cast<double>(s.packets) * 1e9 /
         static_cast<double>(drivers::Vlp16RoomGenerator::kPacketPeriodNs);
}

TEST(VelodyneActuatedStage, ConstantSpeedMountGivesASweepPerHalfTurnCoveringTheTiltedField) {
  Harness h(tilted_vlp16("constant_speed"));
  drivers::Vlp16RoomGenerator::generate(room(0.9), [&h](Time t, std::uint16_t, std::span<const std::byte> payload) {
    h.feed_packet(t, payload);
  });
  const LidarStageStats stats = h.stage.stats();
  EXPECT_TRUE(stats.actuated);
  EXPECT_EQ(stats.decode_errors, 0U);
  EXPECT_EQ(stats.points_without_angle, 0U);
  // Half turns end at 0.25, 0.5 and 0.75 s (2 turns/s): three sweeps.
  ASSERT_EQ(h.summaries.size(), 3U);
  EXPECT_EQ(stats.sweeps, 3U);
  const double per_half_turn = kept_points_per_second(stats) * 0.25;  // a half turn lasts 0.25 s
  for (const SweepSummary& s : h.summaries) {
    EXPECT_NEAR(static_cast<double>(s.points), per_half_turn, per_half_turn * 0.005);
    // A VLP-16 (±15°) tilted 45° on a vertical spin axis sees elevations up to ±60° in the base frame;
    // a static one would stay within ±15°.
    EXPECT_GT(s.max_elevation_deg, 58.0);
    EXPECT_LT(s.max_elevation_deg, 60.5);
    EXPECT_LT(s.min_elevation_deg, -58.0);
    EXPECT_GT(s.min_elevation_deg, -60.5);
  }
}

TEST(VelodyneActuatedStage, IndexPulsesFromTheFeedDriveTheAngle) {
  ActuatorAngleFeed feed;
  Harness h(tilted_vlp16("gpio_index_pulse"), &feed);
  const Time start = room(0).start_time;
  int pulses = 0;
  drivers::Vlp16RoomGenerator::generate(room(1.2), [&](Time t, std::uint16_t, std::span<const std::byte> payload) {
    // One index pulse per turn (0.5 s), delivered when its time has passed, as the GPIO thread would.
    while (start + Duration::seconds(0.5 * pulses) <= t) {
      GpioEdge edge;
      edge.event_time = start + Duration::seconds(0.5 * pulses);
      edge.receive_time = edge.event_time + Duration::microseconds(50);
      ASSERT_TRUE(feed.push_index_pulse(edge));
      ++pulses;
    }
    h.feed_packet(t, payload);
  });
  const LidarStageStats stats = h.stage.stats();
  EXPECT_EQ(stats.angle_pulses_accepted, 3U);
  EXPECT_EQ(stats.angle_pulses_rejected, 0U);
  EXPECT_NEAR(stats.actuator_period_s, 0.5, 1e-6);
  // Pulses at 0, 0.5 and 1.0 s cover the half turns ending at 0.25, 0.5, 0.75 and 1.0 s; the last one is
  // handed over as soon as the 1.0 s pulse and the points after it are in, not a turn later.
  ASSERT_EQ(h.summaries.size(), 4U);
  const double per_half_turn = kept_points_per_second(stats) * 0.25;
  // The first sweep starts at the first pulse, which the decoded packet times (anchored at the first
  // packet's arrival, one packet period after its first firing) place one packet before the stream.
  EXPECT_NEAR(static_cast<double>(h.summaries[0].points), per_half_turn - 384.0, per_half_turn * 0.005);
  for (std::size_t k = 1; k < h.summaries.size(); ++k) {
    EXPECT_NEAR(static_cast<double>(h.summaries[k].points), per_half_turn, per_half_turn * 0.005) << "sweep " << k;
  }
  for (const SweepSummary& s : h.summaries) {
    EXPECT_GT(s.max_elevation_deg, 58.0);
    EXPECT_LT(s.min_elevation_deg, -58.0);
  }
}

TEST(VelodyneActuatedStage, EndOfStreamPlacesThePointsAfterTheLastPulse) {
  ActuatorAngleFeed feed;
  Harness h(tilted_vlp16("gpio_index_pulse"), &feed);
  const Time start = room(0).start_time;
  int pulses = 0;
  drivers::Vlp16RoomGenerator::generate(room(1.5), [&](Time t, std::uint16_t, std::span<const std::byte> payload) {
    while (pulses < 3 && start + Duration::seconds(0.5 * pulses) <= t) {
      GpioEdge edge;
      edge.event_time = start + Duration::seconds(0.5 * pulses);
      edge.receive_time = edge.event_time + Duration::microseconds(50);
      ASSERT_TRUE(feed.push_index_pulse(edge));
      ++pulses;
    }
    h.feed_packet(t, payload);
  });
  // The points after the last pulse (1.0 s) wait for a pulse that never comes.
  ASSERT_EQ(h.summaries.size(), 4U);
  h.finish();
  // End of stream: they are placed with the extrapolated angle, which completes the half turns ending
  // at 1.25 s and 1.5 s.
  ASSERT_EQ(h.summaries.size(), 6U);
  const LidarStageStats stats = h.stage.stats();
  EXPECT_EQ(stats.sweeps, 6U);
  // The decoded times are one packet period later than the firings (see above), so the last packet ends
  // just past 1.5 s: a sliver of the next half turn, not handed over.
  EXPECT_EQ(stats.partial_sweeps_discarded, 1U);
  const double per_half_turn = kept_points_per_second(stats) * 0.25;
  EXPECT_NEAR(static_cast<double>(h.summaries[4].points), per_half_turn, per_half_turn * 0.005);
  EXPECT_NEAR(static_cast<double>(h.summaries[5].points), per_half_turn, per_half_turn * 0.005);
  EXPECT_GT(h.summaries[5].max_elevation_deg, 58.0);
}

TEST(VelodyneActuatedStage, EndOfStreamDiscardsAShortLastSweep) {
  ActuatorAngleFeed feed;
  Harness h(tilted_vlp16("gpio_index_pulse"), &feed);
  const Time start = room(0).start_time;
  int pulses = 0;
  drivers::Vlp16RoomGenerator::generate(room(1.1), [&](Time t, std::uint16_t, std::span<const std::byte> payload) {
    while (start + Duration::seconds(0.5 * pulses) <= t) {
      GpioEdge edge;
      edge.event_time = start + Duration::seconds(0.5 * pulses);
      edge.receive_time = edge.event_time + Duration::microseconds(50);
      ASSERT_TRUE(feed.push_index_pulse(edge));
      ++pulses;
    }
    h.feed_packet(t, payload);
  });
  ASSERT_EQ(h.summaries.size(), 4U);
  h.finish();
  // 1.0 … 1.1 s is 40 % of a half turn: not a sweep.
  EXPECT_EQ(h.summaries.size(), 4U);
  EXPECT_EQ(h.stage.stats().partial_sweeps_discarded, 1U);
}

TEST(VelodyneActuatedStage, NoSweepBeforeAnyIndexPulse) {
  ActuatorAngleFeed feed;
  Harness h(tilted_vlp16("gpio_index_pulse"), &feed);
  drivers::Vlp16RoomGenerator::generate(room(0.2), [&h](Time t, std::uint16_t, std::span<const std::byte> payload) {
    h.feed_packet(t, payload);
  });
  EXPECT_TRUE(h.summaries.empty());
  EXPECT_EQ(h.stage.stats().sweeps, 0U);
}

}  // namespace
}  // namespace cairn::daemon
