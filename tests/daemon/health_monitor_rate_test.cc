// HealthMonitor's per-source rate is in the unit of expected_rate_hz: frames. For a serial source the
// source thread delivers read() chunks (a chunk may hold part of a frame or several), so the rate
// counts the frames its decoder stage found; for UDP and CAN a packet is a frame.

#include <vector>

#include <gtest/gtest.h>

#include "cairn/daemon/health_monitor.h"

namespace cairn::daemon {
namespace {

SourceOptions source(const char* name, TransportKind transport, double expected_rate_hz) {
  SourceOptions s;
  s.name = name;
  s.transport = transport;
  s.expected_rate_hz = expected_rate_hz;
  return s;
}

TEST(HealthMonitorRate, SerialSourceRateCountsDecodedFramesNotReadChunks) {
  RobotProfile profile;
  profile.sources = {source("imu", TransportKind::kSerial, 400.0), source("vlp16", TransportKind::kUdp, 754.0),
                     source("tracks", TransportKind::kCan, 320.0)};
  SourceCounters imu;
  SourceCounters vlp16;
  SourceCounters tracks;
  const Time started = Time::from_ns(1'000'000'000);
  HealthMonitor monitor(profile, {&imu, &vlp16, &tracks}, {}, {}, started);

  // 0.5 s: the IMU's 200 MTData2 messages arrived in 12 read() chunks; 377 lidar datagrams; 160 CAN frames.
  const Time at = started + Duration::milliseconds(500);
  imu.packets = 12;
  imu.frames = 200;
  vlp16.packets = 377;
  tracks.packets = 160;
  for (SourceCounters* c : {&imu, &vlp16, &tracks}) c->last_packet_ns = at.ns();
  const HealthSnapshot h = monitor.sample(at);
  ASSERT_EQ(h.sources.size(), 3U);
  EXPECT_NEAR(h.sources[0].rate_hz, 400.0, 1e-6) << "serial rate from read() chunks instead of frames";
  EXPECT_EQ(h.sources[0].packets, 12U);
  EXPECT_EQ(h.sources[0].frames, 200U);
  EXPECT_NEAR(h.sources[1].rate_hz, 754.0, 1e-6);
  EXPECT_NEAR(h.sources[2].rate_hz, 320.0, 1e-6);
  for (const SourceHealth& s : h.sources) EXPECT_TRUE(s.alive) << s.name;

  // The next period counts only what is new.
  imu.packets = 30;
  imu.frames = 300;
  const HealthSnapshot next = monitor.sample(at + Duration::milliseconds(500));
  EXPECT_NEAR(next.sources[0].rate_hz, 200.0, 1e-6);
}

}  // namespace
}  // namespace cairn::daemon
