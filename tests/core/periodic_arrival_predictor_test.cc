#include "cairn/core/periodic_arrival_predictor.h"

#include <gtest/gtest.h>

namespace cairn {
namespace {

constexpr Duration kPeriod = Duration::milliseconds(5);
constexpr Duration kGrace = Duration::microseconds(200);

Time at(double ms) { return Time::from_ns(static_cast<std::int64_t>(ms * 1e6)); }

void feed_regular(PeriodicArrivalPredictor& p, int count, double jitter_ms = 0.0) {
  for (int k = 0; k < count; ++k) p.record(at(5.0 * k + ((k % 2) != 0 ? jitter_ms : -jitter_ms)));
}

TEST(PeriodicArrivalPredictor, PredictsTheNextArrivalOfARegularProducerAfterWarmUp) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 8);  // 7 intervals: one short of the warm-up
  EXPECT_FALSE(p.next_arrival(at(35.5), kGrace));
  p.record(at(40.0));
  ASSERT_TRUE(p.periodic());
  const std::optional<Time> next = p.next_arrival(at(41.0), kGrace);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->ns(), at(45.0).ns());
  EXPECT_NEAR(static_cast<double>(p.period().ns()), static_cast<double>(kPeriod.ns()), 1.0);
}

TEST(PeriodicArrivalPredictor, KeepsPredictingTheCurrentArrivalDuringTheGrace) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 10);  // last at 45 ms
  EXPECT_EQ(p.next_arrival(at(50.1), kGrace)->ns(), at(50.0).ns());
  // Past the grace the arrival counts as missed and the prediction rolls on by a period.
  EXPECT_EQ(p.next_arrival(at(50.3), kGrace)->ns(), at(55.0).ns());
}

TEST(PeriodicArrivalPredictor, StopsPredictingWhenTheProducerWentQuiet) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 10);  // last at 45 ms; three missed periods are tolerated
  EXPECT_EQ(p.next_arrival(at(62.0), kGrace)->ns(), at(65.0).ns());
  EXPECT_FALSE(p.next_arrival(at(66.0), kGrace));
}

TEST(PeriodicArrivalPredictor, DoesNotPredictAJitteryProducer) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 40, 1.0);  // intervals alternate 3 ms and 7 ms: 40 % deviation
  EXPECT_FALSE(p.periodic());
  PeriodicArrivalPredictor q;
  feed_regular(q, 40, 0.1);  // 4 % deviation
  EXPECT_TRUE(q.periodic());
}

TEST(PeriodicArrivalPredictor, APauseOrABurstStartsTheWarmUpAgain) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 20);  // last at 95 ms
  ASSERT_TRUE(p.periodic());
  p.record(at(400.0));  // a 305 ms pause
  EXPECT_FALSE(p.periodic());
  for (int k = 1; k <= 8; ++k) p.record(at(400.0 + 5.0 * k));
  EXPECT_TRUE(p.periodic());
  p.record(at(440.1));  // 0.1 ms after the last: a burst
  EXPECT_FALSE(p.periodic());
}

TEST(PeriodicArrivalPredictor, FollowsAChangeOfRate) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 10);  // 200 Hz, last at 45 ms
  for (int k = 1; k <= 60; ++k) p.record(at(45.0 + 4.0 * k));  // then 250 Hz
  ASSERT_TRUE(p.periodic());
  EXPECT_NEAR(static_cast<double>(p.period().ns()), 4e6, 1e3);
}

TEST(PeriodicArrivalPredictor, FollowsTheScheduleNotALateArrival) {
  PeriodicArrivalPredictor p;
  feed_regular(p, 10);  // on schedule, last at 45 ms
  p.record(at(50.4));   // 0.4 ms late (the producer woke late)
  ASSERT_TRUE(p.periodic());
  const Time next = *p.next_arrival(at(51.0), kGrace);
  EXPECT_NEAR(static_cast<double>(next.ns()), static_cast<double>(at(55.0).ns()), 0.2e6);  // not 55.4
  p.record(at(54.9));  // early: the phase follows at once
  EXPECT_NEAR(static_cast<double>(p.next_arrival(at(55.5), kGrace)->ns()), static_cast<double>(at(59.9).ns()), 0.05e6);
}

TEST(PeriodicArrivalPredictor, RejectsInvalidOptions) {
  PeriodicArrivalPredictorOptions o;
  o.warm_up = 0;
  EXPECT_THROW(PeriodicArrivalPredictor{o}, std::invalid_argument);
  o = {};
  o.max_period = Duration::microseconds(100);
  EXPECT_THROW(PeriodicArrivalPredictor{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn
