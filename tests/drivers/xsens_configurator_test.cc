// The GoToConfig → SetOutputConfiguration → GoToMeasurement handshake over a real tty: a pty pair
// whose master side is an emulated MTi on its own thread (it streams MTData2 while measuring, answers
// commands like the device, and can be told to misbehave).

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "cairn/drivers/transport/serial_port.h"
#include "cairn/drivers/xsens/xsens_configurator.h"
#include "cairn/drivers/xsens/xsens_error_code.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"
#include "xsens_test_support.h"

namespace cairn::drivers {
namespace {

using xsens_test::from_hex;

enum class Behaviour {
  kLikeAnMti,              // acks every command, echoes the output configuration
  kIgnoresFirstGoToConfig, // drops the first GoToConfig (as when it arrives mid-MTData2 burst)
  kRejectsOutputConfig,    // answers SetOutputConfiguration with Error 33 (invalid parameter)
  kAppliesOtherConfig,     // acknowledges a different configuration than requested
  kSilent,                 // never answers
};

class EmulatedMti final : public XbusFrameSink {
 public:
  EmulatedMti(int master_fd, Behaviour behaviour) : fd_(master_fd), behaviour_(behaviour) {
    thread_ = std::thread([this] { run(); });
  }
  ~EmulatedMti() override {
    stop_ = true;
    thread_.join();
  }
  EmulatedMti(const EmulatedMti&) = delete;
  EmulatedMti& operator=(const EmulatedMti&) = delete;

  std::vector<std::uint8_t> received_mids() {
    std::lock_guard lock(mutex_);
    return received_;
  }
  bool measuring() const { return measuring_; }

  void on_frame(const XbusFrame& f) override {
    {
      std::lock_guard lock(mutex_);
      received_.push_back(f.mid);
    }
    if (behaviour_ == Behaviour::kSilent) return;
    switch (f.mid) {
      case xbus_mid::kGoToConfig:
        if (behaviour_ == Behaviour::kIgnoresFirstGoToConfig && !ignored_once_) {
          ignored_once_ = true;
          return;
        }
        measuring_ = false;
        reply(xbus_mid::kGoToConfigAck, {});
        break;
      case xbus_mid::kSetOutputConfiguration:
        if (measuring_) return reply(xbus_mid::kError, from_hex("04"));
        if (behaviour_ == Behaviour::kRejectsOutputConfig) return reply(xbus_mid::kError, from_hex("21"));
        if (behaviour_ == Behaviour::kAppliesOtherConfig) return reply(xbus_mid::kOutputConfiguration, from_hex("10200064"));
        reply(xbus_mid::kOutputConfiguration, {f.payload.begin(), f.payload.end()});
        break;
      case xbus_mid::kGoToMeasurement:
        measuring_ = true;  // before the ack, so the host sees the new state once acknowledged
        reply(xbus_mid::kGoToMeasurementAck, {});
        break;
      default:
        reply(xbus_mid::kError, from_hex("04"));
    }
  }

 private:
  // Replies arrive after a little line noise and byte by byte, so the host must reassemble them.
  void reply(std::uint8_t mid, const std::vector<std::byte>& payload) {
    std::vector<std::byte> bytes = from_hex("00 FA 13");
    const auto frame = make_xbus_frame(mid, payload);
    bytes.insert(bytes.end(), frame.begin(), frame.end());
    for (const std::byte b : bytes) {
      if (::write(fd_, &b, 1) != 1) return;
    }
  }

  void run() {
    XbusFrameParser parser;
    std::uint16_t counter = 0;
    auto next_sample = std::chrono::steady_clock::now();
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 2) > 0 && (p.revents & POLLIN) != 0) {
        std::byte chunk[256];
        const ssize_t n = ::read(fd_, chunk, sizeof(chunk));
        if (n > 0) parser.feed(std::span<const std::byte>(chunk, static_cast<std::size_t>(n)), *this);
      }
      if (measuring_ && std::chrono::steady_clock::now() >= next_sample) {  // 100 Hz MTData2
        next_sample += std::chrono::milliseconds(10);
        const std::vector<std::byte> packet_counter{std::byte{0x10}, std::byte{0x20}, std::byte{0x02},
                                                    static_cast<std::byte>(counter >> 8),
                                                    static_cast<std::byte>(counter & 0xFF)};
        const auto frame = make_xbus_frame(xbus_mid::kMtData2, packet_counter);
        ++counter;
        if (::write(fd_, frame.data(), frame.size()) < 0) break;
      }
    }
  }

  int fd_;
  Behaviour behaviour_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> measuring_{true};  // powered up and streaming
  bool ignored_once_ = false;
  std::mutex mutex_;
  std::vector<std::uint8_t> received_;
  std::thread thread_;
};

class XsensConfiguratorOverPty : public ::testing::Test {
 protected:
  void SetUp() override {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0 || ::ptsname(master_) == nullptr) {
      GTEST_SKIP() << "posix_openpt unavailable";
    }
    SerialPortOptions options;
    options.device_path = ::ptsname(master_);
    options.baud_rate = 460800;
    port_ = std::make_unique<SerialPort>(options);
    stream_ = std::make_unique<SerialPortByteStream>(*port_);
  }
  void TearDown() override {
    device_.reset();
    stream_.reset();
    port_.reset();
    if (master_ >= 0) ::close(master_);
  }
  void start_device(Behaviour b) { device_ = std::make_unique<EmulatedMti>(master_, b); }

  static XsensConfiguratorOptions fast_options() {
    XsensConfiguratorOptions o;
    o.ack_timeout = Duration::milliseconds(150);
    o.attempts = 3;
    return o;
  }
  static std::vector<XsensOutputEntry> requested() {
    return {{0x1020, kXsensRateEveryMessage}, {0x1060, kXsensRateEveryMessage}, {0x2010, 400},
            {0x4020, 400},                   {0x8020, 400}};
  }

  int master_ = -1;
  std::unique_ptr<SerialPort> port_;
  std::unique_ptr<SerialPortByteStream> stream_;
  std::unique_ptr<EmulatedMti> device_;
};

TEST_F(XsensConfiguratorOverPty, RunsTheHandshakeAndDiscardsMtData2InFlight) {
  start_device(Behaviour::kLikeAnMti);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let MTData2 queue up on the line
  XsensConfigurator configurator(*stream_, fast_options());
  const auto report = configurator.configure(requested());
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->applied, requested());
  EXPECT_EQ(report->go_to_config_sends, 1);
  EXPECT_EQ(report->set_output_configuration_sends, 1);
  EXPECT_EQ(report->go_to_measurement_sends, 1);
  EXPECT_GT(report->frames_discarded, 0U);
  EXPECT_EQ(device_->received_mids(), (std::vector<std::uint8_t>{0x30, 0xC0, 0x10}));
  EXPECT_TRUE(device_->measuring());
}

TEST_F(XsensConfiguratorOverPty, ResendsGoToConfigWhenTheFirstIsNotAcknowledged) {
  start_device(Behaviour::kIgnoresFirstGoToConfig);
  XsensConfigurator configurator(*stream_, fast_options());
  const Time start = monotonic_now();
  const auto report = configurator.configure(requested());
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->go_to_config_sends, 2);
  EXPECT_GE((monotonic_now() - start).ns(), Duration::milliseconds(150).ns());  // waited one ack timeout
  EXPECT_EQ(device_->received_mids(), (std::vector<std::uint8_t>{0x30, 0x30, 0xC0, 0x10}));
}

TEST_F(XsensConfiguratorOverPty, FailsWithTheErrorTextWhenTheDeviceRejectsTheConfiguration) {
  start_device(Behaviour::kRejectsOutputConfig);
  XsensConfigurator configurator(*stream_, fast_options());
  const auto report = configurator.configure(requested());
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.error().message,
            "xsens SetOutputConfiguration: device replied error 33 (0x21): Invalid parameter");
  EXPECT_EQ(device_->received_mids(), (std::vector<std::uint8_t>{0x30, 0xC0}));  // no retry, no GoToMeasurement
}

TEST_F(XsensConfiguratorOverPty, FailsWhenTheDeviceAppliesADifferentConfiguration) {
  start_device(Behaviour::kAppliesOtherConfig);
  XsensConfigurator configurator(*stream_, fast_options());
  const auto report = configurator.configure(requested());
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.error().message.find("device applied [0x1020@100] instead of [0x1020@max"), std::string::npos)
      << report.error().message;
}

TEST_F(XsensConfiguratorOverPty, GivesUpAfterTheConfiguredNumberOfSends) {
  start_device(Behaviour::kSilent);
  XsensConfigurator configurator(*stream_, fast_options());
  const auto result = configurator.go_to_config();
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().message, "xsens GoToConfig: no acknowledgement after 3 sends, 150 ms each");
  EXPECT_EQ(device_->received_mids(), (std::vector<std::uint8_t>{0x30, 0x30, 0x30}));
}

TEST(XsensErrorCode, DescribesKnownAndUnknownCodes) {
  EXPECT_EQ(describe_xsens_error(41),
            "error 41 (0x29): Data overflow: device produces more data than the bus can carry (baud too low)");
  EXPECT_EQ(describe_xsens_error(3), "error 3 (0x03): Period sent is invalid");
  EXPECT_EQ(describe_xsens_error(99), "error 99 (0x63): unknown error code");
}

}  // namespace
}  // namespace cairn::drivers
