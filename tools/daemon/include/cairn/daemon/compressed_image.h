#pragma once
// One camera frame ready for sensor_msgs/CompressedImage (dds.md §3: Header header, string format,
// sequence<uint8> data), handed from a camera stage to the DDS outlet through a LatestValueMailbox.
// MJPEG frames carry the recorded JPEG bytes unchanged (format "jpeg"); YUYV frames are converted to
// RGB and encoded as PNG (format "png", rgb8).

#include <cstdint>
#include <string>
#include <vector>

#include "cairn/core/time.h"

namespace cairn::daemon {

struct CompressedImageFrame {
  Time stamp;    // device time (CLOCK_MONOTONIC) when the record has one, else the receive time
  Time offered;  // CLOCK_MONOTONIC when handed to the outlet
  std::string format;  // "jpeg" | "png"
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t camera_sequence = 0;  // V4L2 buffer sequence from the record
  std::vector<std::uint8_t> data;
};

}  // namespace cairn::daemon

namespace cairn::daemon {

// Where camera stages hand their frames (the DDS outlet). One producer thread per camera index.
class CameraImageSink {
 public:
  virtual ~CameraImageSink() = default;
  // The slot to fill for `camera`, or nullptr when no frame is wanted now (rate limit): the stage then
  // skips the conversion. Never blocks.
  virtual CompressedImageFrame* camera_frame_slot(std::size_t camera, Time now) = 0;
  // Makes the filled slot the camera's newest frame. Never blocks.
  virtual void publish_camera_frame(std::size_t camera) = 0;
};

}  // namespace cairn::daemon
