// TrackDrive: setpoints become command frames every cycle; hold() and the dead-man send zero; the
// last frame before the thread ends is zero; send failures are counted, not thrown.

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/daemon/track_drive.h"
#include "cairn/drivers/can/track_command_encoder.h"

namespace cairn::daemon {
namespace {

struct RecordingSender final : CanFrameSender {
  std::mutex mutex;
  std::vector<drivers::CanFrame> frames;
  std::atomic<bool> fail{false};
  Result<void> send(const drivers::CanFrame& frame) override {
    if (fail.load()) return Error{"bus off"};
    std::lock_guard lock(mutex);
    frames.push_back(frame);
    return {};
  }
  std::string describe() const override { return "test bus"; }
  // The last commanded speed of the left drive (decoded back).
  double last_left(const drivers::TrackCommandEncoding& encoding) {
    std::lock_guard lock(mutex);
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
      auto c = drivers::decode_track_command_frame(encoding, *it);
      if (c && c->left_m_s) return *c->left_m_s;
    }
    return -1.0;
  }
};

DriveOptions options() {
  DriveOptions o;
  o.enabled = true;
  o.source = "tracks";
  o.command = drivers::make_canopen_rpdo_command(drivers::CanopenTpdoPreset{}, 1);
  o.limits.kinematics.track_width_m = 0.5;
  o.limits.max_track_acceleration_m_s2 = 100.0;  // reach the setpoint within a cycle
  o.limits.deadman_timeout = Duration::milliseconds(150);
  o.period_s = 0.005;
  return o;
}

template <typename F>
bool eventually(F&& f) {
  for (int i = 0; i < 400; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(TrackDrive, SendsTheSetpointEveryCycleHoldsStopsOnTheDeadmanAndEndsAtZero) {
  auto sender = std::make_unique<RecordingSender>();
  RecordingSender& bus = *sender;
  const DriveOptions o = options();
  TrackDrive drive(o, std::move(sender));
  std::atomic<bool> stop{false};
  drive.start(stop);
  // Setpoints at 100 Hz for a while: the left drive runs v - w * b / 2.
  const auto feed = [&](double linear, double angular, int count) {
    for (int i = 0; i < count; ++i) {
      drive.set_setpoint({linear, angular}, monotonic_now());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  feed(0.4, 0.4, 20);
  EXPECT_NEAR(bus.last_left(o.command), 0.4 - 0.4 * 0.25, 1e-3);
  // Hold (PAUSE): zero within a cycle, even with setpoints still coming.
  drive.hold(true);
  feed(0.4, 0.0, 5);
  EXPECT_EQ(bus.last_left(o.command), 0.0);
  EXPECT_GT(drive.stats().held_cycles, 0U);
  // Released: still zero until a newer setpoint.
  drive.hold(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(bus.last_left(o.command), 0.0);
  feed(0.3, 0.0, 5);
  EXPECT_NEAR(bus.last_left(o.command), 0.3, 1e-3);
  // No more setpoints: the dead-man stops the tracks.
  EXPECT_TRUE(eventually([&] { return drive.stats().deadman_cycles > 0; }));
  EXPECT_EQ(bus.last_left(o.command), 0.0);
  // A failing bus is counted.
  bus.fail.store(true);
  EXPECT_TRUE(eventually([&] { return drive.stats().send_errors > 0; }));
  bus.fail.store(false);
  feed(0.3, 0.0, 3);
  stop.store(true);
  drive.join();
  EXPECT_EQ(bus.last_left(o.command), 0.0) << "the last command is zero";
  const TrackDriveStats s = drive.stats();
  EXPECT_GT(s.cycles, 40U);
  EXPECT_GE(s.setpoints, 25U);
  // A frame pair per cycle; the bus may fail between the two frames of one.
  EXPECT_EQ((s.frames_sent + s.send_errors) % 2, 0U) << "a frame pair per cycle";
}

TEST(TrackDrive, OpeningARegularFileAsTheBusIsRefusedNamingTheSource) {
  SourceOptions tracks;
  tracks.name = "tracks";
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "cairn-track-drive-regular-file";
  { std::ofstream(file) << "x"; }
  tracks.can.candump_stream_path = file.string();
  try {
    (void)open_can_frame_sender(tracks);
    FAIL() << "a regular file was accepted as a CAN bus";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("drive: source 'tracks'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a character device"), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace cairn::daemon
