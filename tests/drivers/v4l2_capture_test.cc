// V4l2Capture without a camera: this sandbox (and CI) has no /dev/video*, so only the error paths run
// here — a missing device, a file that is not a V4L2 device, bad options. Streaming itself is verified
// on hardware (see docs/DRIVERS.md).
#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/v4l2_capture.h"

namespace cairn::drivers {
namespace {

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no exception";
}

V4l2CaptureOptions options_for(const std::string& path) {
  V4l2CaptureOptions o;
  o.device_path = path;
  o.pixel_format = kFourccYuyv;
  return o;
}

TEST(V4l2Capture, MissingDeviceErrorNamesTheDeviceAndErrno) {
  const std::string path = "/dev/video-cairn-test-missing";
  EXPECT_EQ(error_message([&] { V4l2Capture c(options_for(path)); }),
            "V4L2 camera " + path + ": cannot open: No such file or directory");
}

TEST(V4l2Capture, MissingVideo0IsReportedWhenTheMachineHasNoCamera) {
  if (std::filesystem::exists("/dev/video0")) GTEST_SKIP() << "this machine has /dev/video0";
  EXPECT_EQ(error_message([&] { V4l2Capture c(options_for("/dev/video0")); }),
            "V4L2 camera /dev/video0: cannot open: No such file or directory");
}

TEST(V4l2Capture, CharacterDeviceThatIsNotV4l2IsRejected) {
  EXPECT_EQ(error_message([&] { V4l2Capture c(options_for("/dev/null")); }),
            "V4L2 camera /dev/null: not a V4L2 device (VIDIOC_QUERYCAP unsupported)");
}

TEST(V4l2Capture, RegularFileIsRejected) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "cairn_v4l2_capture_test.bin";
  std::FILE* f = std::fopen(file.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  const std::string what = error_message([&] { V4l2Capture c(options_for(file.string())); });
  std::filesystem::remove(file);
  EXPECT_EQ(what, "V4L2 camera " + file.string() + ": not a V4L2 device (VIDIOC_QUERYCAP unsupported)");
}

TEST(V4l2Capture, UnsupportedPixelFormatAndBadOptionsAreRejectedBeforeOpening) {
  V4l2CaptureOptions o = options_for("/dev/video-cairn-test-missing");
  o.pixel_format = make_fourcc('N', 'V', '1', '2');
  EXPECT_EQ(error_message([&] { V4l2Capture c(o); }),
            "V4L2 camera /dev/video-cairn-test-missing: unsupported pixel format NV12 (supported: YUYV, MJPG)");
  o.pixel_format = kFourccMjpeg;
  o.frame_rate_hz = 0.0;
  EXPECT_NE(error_message([&] { V4l2Capture c(o); }).find("frame_rate_hz must be positive"), std::string::npos);
  o.frame_rate_hz = 30.0;
  o.width = 0;
  EXPECT_NE(error_message([&] { V4l2Capture c(o); }).find("width and height"), std::string::npos);
  o.width = 640;
  o.buffer_count = 1;
  EXPECT_NE(error_message([&] { V4l2Capture c(o); }).find("buffer_count"), std::string::npos);
}

}  // namespace
}  // namespace cairn::drivers
