#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/core/config_reader.h"
#include "cairn/drivers/can/can_signal.h"
#include "cairn/drivers/can/skid_steer_kinematics.h"
#include "cairn/drivers/can/track_command_encoder.h"
#include "cairn/drivers/can/track_motor_command.h"
#include "cairn/drivers/transport/can_socket.h"

namespace cairn::drivers {
namespace {

TEST(SkidSteerKinematics, SlipFactorWidensTheEffectiveTrack) {
  const SkidSteerOptions ideal{0.6, 1.0};
  const SkidSteerOptions slipping{0.6, 1.5};
  const BodyTwist a = body_twist_from_tracks(ideal, {0.4, 1.0});
  EXPECT_DOUBLE_EQ(a.linear_m_s, 0.7);
  EXPECT_DOUBLE_EQ(a.angular_rad_s, 1.0);
  const BodyTwist b = body_twist_from_tracks(slipping, {0.4, 1.0});
  EXPECT_DOUBLE_EQ(b.linear_m_s, 0.7);
  EXPECT_NEAR(b.angular_rad_s, 0.6 / 0.9, 1e-15);
  const TrackSpeeds back = tracks_from_body_twist(slipping, b);
  EXPECT_NEAR(back.left_m_s, 0.4, 1e-15);
  EXPECT_NEAR(back.right_m_s, 1.0, 1e-15);
  const TrackSpeeds spin = tracks_from_body_twist(ideal, {0.0, 2.0});
  EXPECT_DOUBLE_EQ(spin.left_m_s, -0.6);
  EXPECT_DOUBLE_EQ(spin.right_m_s, 0.6);
  EXPECT_THROW(validate(SkidSteerOptions{0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(validate(SkidSteerOptions{0.5, -1.0}), std::invalid_argument);
}

TEST(SkidSteerKinematics, SampleBecomesABodyTwistKeepingItsTimes) {
  TrackEncoderSample s;
  s.receive_time = Time::from_ns(5);
  s.device_time = Time::from_ns(3);
  s.left_velocity_m_s = 1.0;
  s.right_velocity_m_s = 1.0;
  const BodyTwistSample t = body_twist_from_sample({0.5, 1.2}, s);
  EXPECT_EQ(t.receive_time, s.receive_time);
  EXPECT_EQ(t.device_time, s.device_time);
  EXPECT_DOUBLE_EQ(t.twist.linear_m_s, 1.0);
  EXPECT_DOUBLE_EQ(t.twist.angular_rad_s, 0.0);
}

MotorCommandOptions options() {
  MotorCommandOptions o;
  o.kinematics = {0.5, 1.0};
  o.max_track_speed_m_s = 1.0;
  o.max_track_acceleration_m_s2 = 2.0;
  o.deadman_timeout = Duration::milliseconds(200);
  return o;
}

constexpr Duration kCycle = Duration::milliseconds(10);

TEST(MotorCommandLimiter, RampsAtTheAccelerationLimitAndSaturatesKeepingTheRadius) {
  const Time t0 = Time::from_ns(1'000'000'000);
  MotorCommandLimiter limiter(options(), t0);
  Time now = t0;
  limiter.set_setpoint({2.0, 2.0}, now);  // tracks 1.5 / 2.5 → scaled to 0.6 / 1.0
  double previous_right = 0.0;
  MotorCommand c;
  for (int i = 0; i < 100; ++i) {
    now += kCycle;
    if (i % 10 == 0) limiter.set_setpoint({2.0, 2.0}, now);
    c = limiter.step(now);
    EXPECT_EQ(c.reason, MotorCommandReason::kTracking);
    EXPECT_LE(c.tracks.right_m_s - previous_right, 2.0 * 0.01 + 1e-12) << "step " << i;
    previous_right = c.tracks.right_m_s;
  }
  EXPECT_TRUE(c.saturated);
  EXPECT_NEAR(c.tracks.right_m_s, 1.0, 1e-12);
  EXPECT_NEAR(c.tracks.left_m_s, 0.6, 1e-12);
  const MotorCommand first = [&] {
    MotorCommandLimiter fresh(options(), t0);
    fresh.set_setpoint({1.0, 0.0}, t0);
    return fresh.step(t0 + kCycle);
  }();
  EXPECT_NEAR(first.tracks.left_m_s, 0.02, 1e-12);
}

TEST(MotorCommandLimiter, DeadmanSendsZeroWhenSetpointsStop) {
  const Time t0 = Time::from_ns(0);
  MotorCommandLimiter limiter(options(), t0);
  limiter.set_setpoint({0.5, 0.0}, t0);
  Time now = t0;
  MotorCommand c;
  for (int i = 0; i < 20; ++i) c = limiter.step(now += kCycle);
  EXPECT_EQ(c.reason, MotorCommandReason::kTracking);
  EXPECT_GT(c.tracks.left_m_s, 0.0);
  while (now - t0 <= Duration::milliseconds(200)) c = limiter.step(now += kCycle);
  EXPECT_EQ(c.reason, MotorCommandReason::kDeadman);
  EXPECT_EQ(c.tracks.left_m_s, 0.0);
  EXPECT_EQ(c.tracks.right_m_s, 0.0);
}

// The e-stop through the whole command path: limiter → RPDO encoder → frames; the first cycle after
// the e-stop must already carry zero target velocity.
TEST(MotorCommandPath, EstopForcesZeroFramesWithinOneControlCycle) {
  CanopenTpdoPreset mechanics;
  mechanics.left_node_id = 1;
  mechanics.right_node_id = 2;
  mechanics.counts_per_motor_rev = 4096;
  mechanics.gear_ratio = 30;
  mechanics.sprocket_radius_m = 0.1;
  mechanics.right_inverted = true;
  const TrackCommandEncoding encoding = make_canopen_rpdo_command(mechanics, 1);
  const Time t0 = Time::from_ns(0);
  MotorCommandLimiter limiter(options(), t0);
  Time now = t0;
  const auto cycle = [&] {
    now += kCycle;
    const MotorCommand c = limiter.step(now);
    auto frames = encode_track_command(encoding, c.tracks);
    EXPECT_TRUE(frames.ok());
    return std::pair{c, *frames};
  };
  for (int i = 0; i < 50; ++i) {
    limiter.set_setpoint({0.8, 0.0}, now);
    cycle();
  }
  auto [moving, moving_frames] = cycle();
  ASSERT_EQ(moving_frames.count, 2U);
  EXPECT_EQ(moving_frames.frames[0].id, 0x201U);
  EXPECT_EQ(moving_frames.frames[1].id, 0x202U);
  EXPECT_EQ(moving_frames.frames[0].len, 4);
  const double counts_per_m_s = 4096.0 * 30.0 / (2.0 * std::numbers::pi * 0.1);
  CanSignalSpec target;  // 0x60FF INTEGER32 LE at offset 0
  EXPECT_EQ(*read_signal_raw(target, moving_frames.frames[0].payload()), std::llround(0.8 * counts_per_m_s));
  EXPECT_EQ(*read_signal_raw(target, moving_frames.frames[1].payload()), -std::llround(0.8 * counts_per_m_s));

  limiter.set_estop(true);
  limiter.set_setpoint({0.8, 0.0}, now);  // a setpoint during the e-stop changes nothing
  auto [stopped, stopped_frames] = cycle();
  EXPECT_EQ(stopped.reason, MotorCommandReason::kEstop);
  EXPECT_EQ(*read_signal_raw(target, stopped_frames.frames[0].payload()), 0);
  EXPECT_EQ(*read_signal_raw(target, stopped_frames.frames[1].payload()), 0);

  limiter.set_estop(false);
  auto [released, released_frames] = cycle();
  EXPECT_EQ(released.reason, MotorCommandReason::kNoSetpoint) << "release alone must not restart motion";
  EXPECT_EQ(*read_signal_raw(target, released_frames.frames[0].payload()), 0);
  limiter.set_setpoint({0.8, 0.0}, now);
  auto [resumed, resumed_frames] = cycle();
  EXPECT_EQ(resumed.reason, MotorCommandReason::kTracking);
  EXPECT_NEAR(resumed.tracks.left_m_s, 0.02, 1e-12) << "ramps up again from zero";
}

TEST(MotorCommandLimiter, EstopPulseShorterThanACycleStillStops) {
  MotorCommandLimiter limiter(options(), Time::from_ns(0));
  limiter.set_setpoint({0.5, 0.0}, Time::from_ns(0));
  EXPECT_GT(limiter.step(Time::from_ns(0) + kCycle).tracks.left_m_s, 0.0);
  limiter.set_estop(true);
  limiter.set_estop(false);
  const MotorCommand c = limiter.step(Time::from_ns(0) + kCycle * 2);
  EXPECT_EQ(c.reason, MotorCommandReason::kEstop);
  EXPECT_EQ(c.tracks.left_m_s, 0.0);
}

TEST(TrackCommandEncoder, CustomSharedFrameFromYaml) {
  ConfigMap map = ConfigMap::load_string(R"(preset: custom
left:  {id: 0x321, offset_bytes: 0, length_bytes: 2, byte_order: big, scale: 0.001}
right: {id: 0x321, offset_bytes: 2, length_bytes: 2, byte_order: big, scale: 0.001}
)", "command.yaml");
  const TrackCommandEncoding encoding = read_track_command_encoding(map);
  map.finish();
  auto frames = encode_track_command(encoding, {-0.5, 40.0});
  ASSERT_TRUE(frames.ok());
  ASSERT_EQ(frames->count, 1U);
  const CanFrame& f = frames->frames[0];
  EXPECT_EQ(f.id, 0x321U);
  EXPECT_EQ(f.len, 4);
  EXPECT_EQ(f.data[0], 0xFE);  // -500 big-endian = FE 0C
  EXPECT_EQ(f.data[1], 0x0C);
  EXPECT_EQ(f.data[2], 0x7F);  // 40000 saturates to 32767
  EXPECT_EQ(f.data[3], 0xFF);
  EXPECT_TRUE(frames->saturated);
  EXPECT_FALSE(encode_track_command(encoding, {std::nan(""), 0.0}).ok());
}

// The drive controller's side: what encode writes, decode reads back (within one count), per side;
// frames of other ids and frames too short for their signal are told apart.
TEST(TrackCommandEncoder, DecodesTheFramesItEncodes) {
  CanopenTpdoPreset mechanics;
  mechanics.counts_per_motor_rev = 4096;
  mechanics.gear_ratio = 30;
  mechanics.right_inverted = true;
  const TrackCommandEncoding encoding = make_canopen_rpdo_command(mechanics, 1);
  auto frames = encode_track_command(encoding, {0.31, -0.12});
  ASSERT_TRUE(frames.ok());
  ASSERT_EQ(frames->count, 2U);
  const double count_m_s = encoding.left.scale;
  auto left = decode_track_command_frame(encoding, frames->frames[0]);
  ASSERT_TRUE(left.ok());
  ASSERT_TRUE(left->left_m_s.has_value());
  EXPECT_FALSE(left->right_m_s.has_value());
  EXPECT_NEAR(*left->left_m_s, 0.31, std::abs(count_m_s));
  auto right = decode_track_command_frame(encoding, frames->frames[1]);
  ASSERT_TRUE(right.ok());
  ASSERT_TRUE(right->right_m_s.has_value());
  EXPECT_NEAR(*right->right_m_s, -0.12, std::abs(count_m_s)) << "the inversion is undone";
  CanFrame other = frames->frames[0];
  other.id = 0x181;
  auto none = decode_track_command_frame(encoding, other);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->left_m_s || none->right_m_s);
  CanFrame short_frame = frames->frames[0];
  short_frame.len = 2;
  EXPECT_FALSE(decode_track_command_frame(encoding, short_frame).ok());
}

// In this sandbox the kernel has no AF_CAN: opening an existing (non-CAN) interface must say so.
TEST(CanSocketAvailability, MissingAfCanIsReportedAsSocketCanNotAvailable) {
  CanSocketOptions o;
  o.interface_name = "lo";
  std::string what;
  try {
    CanSocket socket(o);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  ASSERT_FALSE(what.empty());
  if (what.find("Address family not supported") == std::string::npos) {
    GTEST_SKIP() << "this kernel has SocketCAN (" << what << ")";
  }
  EXPECT_EQ(what.rfind("SocketCAN not available: ", 0), 0U) << what;
  EXPECT_NE(what.find("'lo'"), std::string::npos) << what;
}

}  // namespace
}  // namespace cairn::drivers
