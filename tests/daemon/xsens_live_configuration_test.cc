// A live Xsens source configures the device's output before its reader starts: the daemon's side of the
// handshake against an emulated MTi on a pseudo-terminal.

#include <pty.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/core/packet_pool.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/raw_packet_fanout.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_mtdata2.h"
#include "cairn/drivers/xsens/xsens_output_configuration.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"

namespace cairn::daemon {
namespace {

// The device end of the pty: answers GoToConfig, SetOutputConfiguration (echoing it) and GoToMeasurement
// unless `mute`, and remembers the requested configuration.
class EmulatedMti final : public drivers::XbusFrameSink {
 public:
  explicit EmulatedMti(bool mute) : mute_(mute) {
    if (openpty(&master_, &slave_, name_, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    thread_ = std::thread([this] { run(); });
  }
  ~EmulatedMti() override {
    stop_.store(true);
    thread_.join();
    close(master_);
    close(slave_);
  }
  std::string path() const { return name_; }
  std::vector<drivers::XsensOutputEntry> requested() const {
    std::lock_guard lock(mutex_);
    return requested_;
  }
  std::vector<std::uint8_t> mids() const {
    std::lock_guard lock(mutex_);
    return mids_;
  }

  void on_frame(const drivers::XbusFrame& frame) override {
    std::lock_guard lock(mutex_);
    mids_.push_back(frame.mid);
    if (mute_) return;
    std::vector<std::byte> reply;
    if (frame.mid == drivers::xbus_mid::kSetOutputConfiguration) {
      requested_ = drivers::parse_xsens_output_configuration(frame.payload).value_or(std::vector<drivers::XsensOutputEntry>{});
      reply = drivers::make_xbus_frame(drivers::xbus_mid::kOutputConfiguration, frame.payload);
    } else {
      reply = drivers::make_xbus_frame(static_cast<std::uint8_t>(frame.mid + 1));
    }
    ASSERT_EQ(write(master_, reply.data(), reply.size()), static_cast<ssize_t>(reply.size()));
  }

 private:
  void run() {
    std::byte buffer[256];
    while (!stop_.load()) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(master_, &set);
      timeval tv{0, 10000};
      if (select(master_ + 1, &set, nullptr, nullptr, &tv) <= 0) continue;
      const ssize_t n = read(master_, buffer, sizeof(buffer));
      if (n > 0) parser_.feed(std::span<const std::byte>(buffer, static_cast<std::size_t>(n)), *this);
    }
  }

  bool mute_;
  mutable std::mutex mutex_;
  std::vector<drivers::XsensOutputEntry> requested_;
  std::vector<std::uint8_t> mids_;
  int master_ = -1;
  int slave_ = -1;
  char name_[128] = {};
  drivers::XbusFrameParser parser_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

SourceOptions xsens_source(const std::string& path, std::uint16_t rate_hz) {
  SourceOptions s;
  s.name = "imu";
  s.device = DeviceKind::kXsensMti;
  s.transport = TransportKind::kSerial;
  s.serial.device_path = path;
  s.serial.baud_rate = 115200;
  s.xsens.imu_rate_hz = rate_hz;
  s.xsens.ack_timeout_s = 0.1;
  s.xsens.attempts = 2;
  return s;
}

TEST(XsensLiveConfiguration, ConfiguresTheImuOutputBeforeReading) {
  EmulatedMti device(/*mute=*/false);
  const SourceOptions options = xsens_source(device.path(), 400);
  PacketPool pool("imu", 8, 4096);
  RawPacketFanout fanout(pool);
  SourceCounters counters;
  auto source = open_device_source(options, {0}, fanout, counters, 0);
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(device.requested(), xsens_imu_output_configuration(400));
  const std::vector<std::uint8_t> mids = device.mids();
  ASSERT_EQ(mids.size(), 3U);
  EXPECT_EQ(mids[0], drivers::xbus_mid::kGoToConfig);
  EXPECT_EQ(mids[1], drivers::xbus_mid::kSetOutputConfiguration);
  EXPECT_EQ(mids[2], drivers::xbus_mid::kGoToMeasurement);
}

TEST(XsensLiveConfiguration, OutputListHasTheDeviceClockInEveryMessage) {
  const auto entries = xsens_imu_output_configuration(100);
  bool sample_time_fine = false;
  for (const auto& e : entries) {
    if (e.xdi == static_cast<std::uint16_t>(drivers::XsensDataId::kSampleTimeFine)) {
      sample_time_fine = e.rate_hz == drivers::kXsensRateEveryMessage;
    } else if (e.xdi != static_cast<std::uint16_t>(drivers::XsensDataId::kPacketCounter)) {
      EXPECT_EQ(e.rate_hz, 100);
    }
  }
  EXPECT_TRUE(sample_time_fine);
}

TEST(XsensLiveConfiguration, SilentDeviceFailsStartUpAfterTheRetries) {
  EmulatedMti device(/*mute=*/true);
  const SourceOptions options = xsens_source(device.path(), 100);
  PacketPool pool("imu", 8, 4096);
  RawPacketFanout fanout(pool);
  SourceCounters counters;
  try {
    (void)open_device_source(options, {0}, fanout, counters, 0);
    FAIL() << "expected the handshake to fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("source 'imu': Xsens configuration on " + device.path() + " failed"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(device.mids().size(), 2U) << "GoToConfig sent `attempts` times, nothing after it";
}

TEST(XsensLiveConfiguration, NoHandshakeWithoutARate) {
  EmulatedMti device(/*mute=*/true);
  const SourceOptions options = xsens_source(device.path(), 0);
  PacketPool pool("imu", 8, 4096);
  RawPacketFanout fanout(pool);
  SourceCounters counters;
  auto source = open_device_source(options, {0}, fanout, counters, 0);
  ASSERT_NE(source, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_TRUE(device.mids().empty());
}

}  // namespace
}  // namespace cairn::daemon
