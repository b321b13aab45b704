// TI mmWave CLI script (protocols.md §5.3): parsing, generation, derived FMCW parameters, and the
// configurator's line-by-line handshake against an emulated device on a pty pair.

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cairn/drivers/radar/ti_mmwave_cli_script.h"
#include "cairn/drivers/radar/ti_mmwave_configurator.h"

namespace cairn::drivers {
namespace {

// §5.3 typical IWR1843 sequence as a visualizer .cfg, with comments and CRLF line ends.
const char* kTypicalCfg =
    "% IWR1843 typical configuration\r\n"
    "sensorStop\r\nflushCfg\r\ndfeDataOutputMode 1\r\nchannelCfg 15 7 0\r\nadcCfg 2 1\r\n"
    "adcbufCfg -1 0 1 1 1\r\nprofileCfg 0 77 267 7 57.14 0 0 70 1 256 5209 0 0 30\r\n"
    "chirpCfg 0 0 0 0 0 0 0 1\r\nchirpCfg 1 1 0 0 0 0 0 4\r\nchirpCfg 2 2 0 0 0 0 0 2\r\n"
    "frameCfg 0 2 16 0 100 1 0\r\nlowPower 0 0\r\nguiMonitor -1 1 1 0 0 0 1\r\n"
    "\r\n"
    "cfarCfg -1 0 2 8 4 3 0 15 1\r\ncfarCfg -1 1 0 4 2 3 1 15 1\r\nmultiObjBeamForming -1 1 0.5\r\n"
    "clutterRemoval -1 0\r\ncalibDcRangeSig -1 0 -5 8 256\r\nextendedMaxVelocity -1 0\r\n"
    "lvdsStreamCfg -1 0 0 0\r\n"
    "compRangeBiasAndRxChanPhase 0.0 1 0 1 0 1 0 1 0 1 0 1 0 1 0 1 0 1 0 1 0 1 0 1 0\r\n"
    "measureRangeBiasAndRxChanPhase 0 1.5 0.2\r\nCQRxSatMonitor 0 3 5 121 0\r\nCQSigImgMonitor 0 127 4\r\n"
    "analogMonitor 0 0\r\naoaFovCfg -1 -90 90 -90 90\r\ncfarFovCfg -1 0 0 8.92\r\ncfarFovCfg -1 1 -1 1.00\r\n"
    "calibData 0 0 0\r\nsensorStart\r\n";

TEST(TiMmwaveCliScript, ParsesTheTypicalSequenceAndItMatchesTheGeneratedScript) {
  auto parsed = parse_ti_mmwave_cli_script(kTypicalCfg);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->size(), 30U);
  EXPECT_EQ((*parsed)[6].name, "profileCfg");
  EXPECT_EQ((*parsed)[6].arguments[4], "57.14");
  const auto generated = make_ti_mmwave_cli_script(TiMmwaveRadarConfig{});
  EXPECT_EQ(render_ti_mmwave_cli_script(generated), render_ti_mmwave_cli_script(*parsed));
}

TEST(TiMmwaveCliScript, StructuredConfigRoundTripsThroughTheScript) {
  TiMmwaveRadarConfig c;
  c.profile.start_frequency_ghz = 60.0;
  c.profile.num_adc_samples = 128;
  c.frame.frame_periodicity_ms = 33.333;
  c.frame.num_loops = 32;
  c.gui_monitor.range_doppler_heat_map = 1;
  const std::string text = render_ti_mmwave_cli_script(make_ti_mmwave_cli_script(c));
  auto parsed = parse_ti_mmwave_cli_script(text);
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  auto back = ti_mmwave_config_from_commands(*parsed);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->profile.start_frequency_ghz, 60.0);
  EXPECT_EQ(back->profile.num_adc_samples, 128);
  EXPECT_EQ(back->profile.ramp_end_time_us, 57.14);
  EXPECT_EQ(back->frame.frame_periodicity_ms, 33.333);
  EXPECT_EQ(back->frame.num_loops, 32);
  EXPECT_EQ(back->gui_monitor.range_doppler_heat_map, 1);
  ASSERT_EQ(back->chirps.size(), 3U);
  EXPECT_EQ(back->chirps[1].tx_enable_mask, 4);
}

TEST(TiMmwaveCliScript, DerivedParametersMatchTheWorkedExample) {
  const auto d = derive_ti_mmwave_parameters(TiMmwaveRadarConfig{});  // §5.3 profile
  EXPECT_EQ(d.num_tx, 3);
  EXPECT_NEAR(d.range_resolution_m, 0.044, 0.0005);
  EXPECT_NEAR(d.max_range_m, 11.2, 0.05);
  EXPECT_NEAR(d.chirp_period_us, 324.14, 1e-9);
  EXPECT_NEAR(d.loop_period_us, 972.42, 1e-9);
  EXPECT_NEAR(d.max_velocity_m_s, 1.0, 0.005);
  EXPECT_NEAR(d.velocity_resolution_m_s, 0.125, 0.001);
  EXPECT_NEAR(d.frame_rate_hz, 10.0, 1e-12);
}

TEST(TiMmwaveCliScript, RejectsUnknownCommandsAndWrongArgumentCountsWithLineNumbers) {
  auto r = parse_ti_mmwave_cli_script("sensorStop\n% c\nfrobnicate 1 2\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("line 3"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("frobnicate"), std::string::npos);
  r = parse_ti_mmwave_cli_script("frameCfg 0 2 16 0 100 1\n");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("takes 7 arguments, got 6"), std::string::npos) << r.error().message;
  auto parsed = parse_ti_mmwave_cli_script("profileCfg 0 77 267 7 x 0 0 70 1 256 5209 0 0 30\nframeCfg 0 2 16 0 100 1 0\n");
  ASSERT_TRUE(parsed.ok());
  auto cfg = ti_mmwave_config_from_commands(*parsed);
  ASSERT_FALSE(cfg.ok());
  EXPECT_NE(cfg.error().message.find("profileCfg"), std::string::npos);
}

// Emulated EVM CLI port: echoes each line with the prompt, answers "Done", except configured failures.
class EmulatedTiCli {
 public:
  EmulatedTiCli() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ >= 0 && ::grantpt(master_) == 0 && ::unlockpt(master_) == 0) slave_ = ::ptsname(master_);
  }
  ~EmulatedTiCli() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
  }
  bool ok() const { return !slave_.empty(); }
  const std::string& slave() const { return slave_; }
  std::string received() {
    std::lock_guard lock(mutex_);
    return received_;
  }
  void start() {
    thread_ = std::thread([this] { run(); });
  }

 private:
  void reply(const std::string& s) { (void)!::write(master_, s.data(), s.size()); }
  void run() {
    std::string line;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      char c;
      if (::read(master_, &c, 1) != 1) continue;
      if (c != '\n') {
        line += c;
        continue;
      }
      {
        std::lock_guard lock(mutex_);
        received_ += line + "\n";
      }
      reply(line + "\r\n");  // echo
      if (line == "sensorStop" && !started_) {
        reply("Ignored: Sensor is already stopped\r\n");
      } else if (line.rfind("frameCfg 0 2 16 0 0", 0) == 0) {
        reply("Error -1\r\n");
      } else if (line.rfind("version", 0) == 0) {
        // silent: the configurator must time out
      } else if (line.rfind("bogus", 0) == 0) {
        reply("'bogus' is not recognized as a CLI command\r\n");
      } else {
        if (line == "sensorStart") started_ = true;
        reply("Done\r\n");
      }
      reply("mmwDemo:/>");
      line.clear();
    }
  }
  int master_ = -1;
  std::string slave_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool started_ = false;
  std::mutex mutex_;
  std::string received_;
};

SerialPort open_cli(const EmulatedTiCli& dev) {
  SerialPortOptions o;
  o.device_path = dev.slave();
  o.baud_rate = 115200;
  return SerialPort(o);
}

TEST(TiMmwaveConfigurator, SendsEveryLineInOrderWaitingForDone) {
  EmulatedTiCli dev;
  if (!dev.ok()) GTEST_SKIP() << "no pty available";
  SerialPort port = open_cli(dev);
  dev.start();
  TiMmwaveConfigurator configurator(port);
  const auto script = make_ti_mmwave_cli_script(TiMmwaveRadarConfig{});
  TiMmwaveConfigureReport report;
  const auto r = configurator.configure(script, &report);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(report.all_done());
  ASSERT_EQ(report.replies.size(), script.size());
  EXPECT_EQ(report.replies[0].outcome, TiMmwaveCommandReply::Outcome::kIgnored);
  EXPECT_EQ(report.replies[1].outcome, TiMmwaveCommandReply::Outcome::kDone);
  EXPECT_TRUE(report.replies[1].reply_lines.empty());
  EXPECT_EQ(dev.received(), render_ti_mmwave_cli_script(script));
}

TEST(TiMmwaveConfigurator, StopsAtTheFirstErrorReplyAndNamesTheCommand) {
  EmulatedTiCli dev;
  if (!dev.ok()) GTEST_SKIP() << "no pty available";
  SerialPort port = open_cli(dev);
  dev.start();
  TiMmwaveConfigurator configurator(port);
  TiMmwaveRadarConfig c;
  c.frame.frame_periodicity_ms = 0;  // the emulated device rejects frameCfg with period 0
  const auto script = make_ti_mmwave_cli_script(c);
  TiMmwaveConfigureReport report;
  const auto r = configurator.configure(script, &report);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'frameCfg 0 2 16 0 0 1 0' failed: Error -1"), std::string::npos) << r.error().message;
  EXPECT_EQ(report.replies.back().outcome, TiMmwaveCommandReply::Outcome::kError);
  EXPECT_LT(report.replies.size(), script.size());
  const std::string sent = dev.received();
  EXPECT_EQ(sent.find("lowPower"), std::string::npos);  // nothing after the failing command
}

TEST(TiMmwaveConfigurator, TimesOutOnASilentDeviceAndRecognisesUnknownCommandReplies) {
  EmulatedTiCli dev;
  if (!dev.ok()) GTEST_SKIP() << "no pty available";
  SerialPort port = open_cli(dev);
  dev.start();
  TiMmwaveConfiguratorOptions o;
  o.reply_timeout = Duration::milliseconds(200);
  TiMmwaveConfigurator configurator(port, o);
  const Time t0 = monotonic_now();
  auto r = configurator.configure({{"version", {}}});
  const Duration waited = monotonic_now() - t0;
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no reply to 'version' within 200 ms"), std::string::npos) << r.error().message;
  EXPECT_GE(waited, Duration::milliseconds(190));
  EXPECT_LT(waited, Duration::milliseconds(2000));
  // The late prompt of the silent command must not be taken for the next reply.
  const TiMmwaveCommandReply bogus = configurator.send({"bogus", {}});
  EXPECT_EQ(bogus.outcome, TiMmwaveCommandReply::Outcome::kError);
  const TiMmwaveCommandReply ok = configurator.send({"flushCfg", {}});
  EXPECT_EQ(ok.outcome, TiMmwaveCommandReply::Outcome::kDone);
}

}  // namespace
}  // namespace cairn::drivers
