// The e-stop path end to end in pure logic: GPIO edges → EstopInput → MotorCommandLimiter::step(),
// one step per 10 ms control cycle, as the control thread runs it.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cairn/drivers/can/track_motor_command.h"
#include "cairn/drivers/gpio/estop_input.h"

namespace cairn::drivers {
namespace {

constexpr Duration kCycle = Duration::milliseconds(10);
constexpr std::uint32_t kLine = 23;

GpioEdge edge(GpioEdge::Direction d, Time t, std::uint32_t line = kLine) {
  GpioEdge e;
  e.line = line;
  e.direction = d;
  e.event_time = t;
  e.receive_time = t + Duration::microseconds(50);
  return e;
}
GpioEdge pressed_edge(Time t) { return edge(GpioEdge::Direction::kFalling, t); }  // active-low button
GpioEdge released_edge(Time t) { return edge(GpioEdge::Direction::kRising, t); }

bool moving(const MotorCommand& c) { return std::abs(c.tracks.left_m_s) + std::abs(c.tracks.right_m_s) > 0.0; }

class EstopPath : public ::testing::Test {
 protected:
  EstopPath() : limiter_(motor_options(), t_), estop_(estop_options(), limiter_, t_) {
    estop_.on_level(true, t_);  // button released (pulled up) at start-up
    t_ += Duration::milliseconds(30);
    estop_.update(t_);
  }

  static MotorCommandOptions motor_options() {
    MotorCommandOptions o;
    o.max_track_acceleration_m_s2 = 10.0;
    return o;
  }
  static EstopInputOptions estop_options() {
    EstopInputOptions o;
    o.line = kLine;
    o.active_low = true;
    o.debounce = Duration::milliseconds(20);
    return o;
  }

  // One control cycle: the reader thread's update(), then the control thread's step().
  MotorCommand cycle() {
    t_ += kCycle;
    estop_.update(t_);
    return limiter_.step(t_);
  }
  void drive() { limiter_.set_setpoint({0.5, 0.0}, t_); }

  Time t_ = Time::from_ns(1'000'000'000);
  MotorCommandLimiter limiter_;
  EstopInput estop_;
};

TEST_F(EstopPath, ActiveEstopStopsMotorCommandsOnTheFirstCycleAfterTheEdge) {
  ASSERT_FALSE(estop_.active());
  for (int i = 0; i < 10; ++i) {
    drive();
    cycle();
  }
  drive();
  const MotorCommand before = cycle();
  ASSERT_TRUE(moving(before));
  ASSERT_EQ(before.reason, MotorCommandReason::kTracking);

  estop_.on_edge(pressed_edge(t_ + Duration::milliseconds(3)));  // between two cycles
  drive();                                                        // autonomy keeps commanding
  const MotorCommand after = cycle();
  EXPECT_EQ(after.reason, MotorCommandReason::kEstop);
  EXPECT_EQ(after.tracks.left_m_s, 0.0);
  EXPECT_EQ(after.tracks.right_m_s, 0.0);
  EXPECT_TRUE(estop_.active());
  EXPECT_EQ(estop_.counts().presses, 1U);
}

TEST_F(EstopPath, ReleaseNeedsDebounceThenAFreshSetpoint) {
  drive();
  cycle();
  estop_.on_edge(pressed_edge(t_ + Duration::milliseconds(1)));
  drive();
  EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);

  const Time release = t_ + Duration::milliseconds(2);
  estop_.on_edge(released_edge(release));
  EXPECT_TRUE(estop_.release_pending());
  drive();  // a setpoint from before the release takes effect
  EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);  // 8 ms after the release: still debouncing
  EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);  // 18 ms
  const MotorCommand released = cycle();                  // 28 ms: released, but the old setpoint is void
  EXPECT_FALSE(estop_.active());
  EXPECT_EQ(released.reason, MotorCommandReason::kNoSetpoint);
  EXPECT_FALSE(moving(released));
  EXPECT_EQ(cycle().reason, MotorCommandReason::kNoSetpoint);
  drive();  // fresh setpoint after the release
  const MotorCommand resumed = cycle();
  EXPECT_EQ(resumed.reason, MotorCommandReason::kTracking);
  EXPECT_TRUE(moving(resumed));
  EXPECT_EQ(estop_.counts().releases, 2U);  // start-up release + this one
}

TEST_F(EstopPath, ContactBounceOnReleaseKeepsTheRobotStopped) {
  estop_.on_edge(pressed_edge(t_ + Duration::milliseconds(1)));
  EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);
  // Bouncing contact: released / pressed every 4 ms for 30 ms, then stays released.
  Time t = t_ + Duration::milliseconds(1);
  for (int i = 0; i < 4; ++i) {
    estop_.on_edge(released_edge(t));
    estop_.on_edge(pressed_edge(t + Duration::milliseconds(4)));
    t += Duration::milliseconds(8);
  }
  estop_.on_edge(released_edge(t));
  EXPECT_EQ(estop_.counts().bounces, 4U);
  EXPECT_EQ(estop_.counts().presses, 1U);
  // Stable from `t`: still stopped before t + 20 ms, released after.
  while (t_ + kCycle < t + Duration::milliseconds(20)) {
    drive();
    EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);
  }
  cycle();
  EXPECT_FALSE(estop_.active());
}

TEST_F(EstopPath, PressShorterThanACycleStillStopsOneCycle) {
  drive();
  cycle();
  const Time press = t_ + Duration::milliseconds(2);
  estop_.on_edge(pressed_edge(press));
  estop_.on_edge(released_edge(press + Duration::milliseconds(1)));
  drive();
  EXPECT_EQ(cycle().reason, MotorCommandReason::kEstop);
}

TEST_F(EstopPath, EdgesOfOtherLinesAreIgnored) {
  estop_.on_edge(edge(GpioEdge::Direction::kFalling, t_, kLine + 1));
  EXPECT_FALSE(estop_.active());
  EXPECT_EQ(estop_.counts().foreign_edges, 1U);
}

TEST(EstopInput, StartsActiveUntilTheLineReadsReleased) {
  MotorCommandLimiter limiter(MotorCommandOptions{}, Time::from_ns(0));
  EstopInputOptions o;
  o.debounce = Duration::milliseconds(5);
  EstopInput estop(o, limiter, Time::from_ns(0));
  EXPECT_TRUE(estop.active());
  EXPECT_TRUE(limiter.estop_active());
  estop.update(Time::from_ns(100'000'000));
  EXPECT_TRUE(estop.active());  // nothing said the button is released
  estop.on_level(true, Time::from_ns(100'000'000));
  estop.update(Time::from_ns(104'000'000));
  EXPECT_TRUE(estop.active());
  estop.update(Time::from_ns(105'000'000));
  EXPECT_FALSE(estop.active());
  EXPECT_FALSE(limiter.estop_active());
}

TEST(EstopInput, ActiveHighButtonPressesOnRisingEdge) {
  MotorCommandLimiter limiter(MotorCommandOptions{}, Time::from_ns(0));
  EstopInputOptions o;
  o.line = 4;
  o.active_low = false;
  o.debounce = Duration();
  o.start_active = false;
  EstopInput estop(o, limiter, Time::from_ns(0));
  EXPECT_FALSE(limiter.estop_active());
  GpioEdge rising;
  rising.line = 4;
  rising.direction = GpioEdge::Direction::kRising;
  rising.event_time = Time::from_ns(10);
  estop.on_edge(rising);
  EXPECT_TRUE(limiter.estop_active());
  GpioEdge falling = rising;
  falling.direction = GpioEdge::Direction::kFalling;
  falling.event_time = Time::from_ns(20);
  estop.on_edge(falling);  // zero debounce: released on the edge
  EXPECT_FALSE(limiter.estop_active());
}

TEST(EstopInput, NegativeDebounceIsRejected) {
  MotorCommandLimiter limiter(MotorCommandOptions{}, Time::from_ns(0));
  EstopInputOptions o;
  o.debounce = Duration::milliseconds(-1);
  EXPECT_THROW(EstopInput(o, limiter, Time::from_ns(0)), std::invalid_argument);
}

}  // namespace
}  // namespace cairn::drivers
