// The live camera and GPIO sources refuse to start when their device is missing, with a message that
// names the source and the device. (No /dev/video* or /dev/gpiochip* exists in CI; streaming is
// verified on hardware.)
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/core/packet_pool.h"
#include "cairn/daemon/camera_gpio_sources.h"
#include "cairn/daemon/raw_packet_fanout.h"

namespace cairn::daemon {
namespace {

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no exception";
}

class CameraGpioSources : public ::testing::Test {
 protected:
  PacketPool pool_{"test", 8, 4096};
  RawPacketFanout fanout_{pool_};
  SourceCounters counters_;
};

TEST_F(CameraGpioSources, MissingCameraNamesSourceAndDevice) {
  SourceOptions o;
  o.name = "front_camera";
  o.device = DeviceKind::kV4l2Camera;
  o.transport = TransportKind::kV4l2;
  o.v4l2.device_path = "/dev/video-cairn-test-missing";
  o.v4l2.pixel_format = "MJPG";
  EXPECT_EQ(error_message([&] { auto s = make_v4l2_device_source(o, {0}, fanout_, counters_, 0); }),
            "source 'front_camera': V4L2 camera /dev/video-cairn-test-missing: cannot open: No such file or directory");
}

TEST_F(CameraGpioSources, UnsupportedPixelFormatIsRefusedBeforeOpening) {
  SourceOptions o;
  o.name = "cam";
  o.transport = TransportKind::kV4l2;
  o.v4l2.device_path = "/dev/video-cairn-test-missing";
  o.v4l2.pixel_format = "NV12";
  EXPECT_EQ(error_message([&] { auto s = make_v4l2_device_source(o, {0}, fanout_, counters_, 0); }),
            "source 'cam': V4L2 camera /dev/video-cairn-test-missing: unsupported pixel format 'NV12' "
            "(supported: YUYV, MJPG)");
}

TEST_F(CameraGpioSources, MissingGpioChipNamesSourceChipAndLine) {
  SourceOptions o;
  o.name = "actuator_index";
  o.device = DeviceKind::kGpioIndexPulse;
  o.transport = TransportKind::kGpio;
  o.gpio.chip = "gpiochip-cairn-test-missing";
  o.gpio.line = 17;
  o.gpio.edge = "rising";
  EXPECT_EQ(error_message([&] { auto s = make_gpio_device_source(o, {0}, fanout_, counters_, 0); }),
            "source 'actuator_index': GPIO gpiochip-cairn-test-missing line 17: cannot open chip: No such file or "
            "directory");
}

}  // namespace
}  // namespace cairn::daemon
