#pragma once
// Measurement types produced by the decoders. Every measurement carries the host CLOCK_MONOTONIC
// receive time; where the device stamps its own clock, `device_time` holds it in the device's epoch
// (converted to host time by a per-device clock model, not here).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/time.h"

namespace cairn {

// Which kind of byte stream a raw packet came from; decides how it is recorded and decoded.
enum class StreamKind : std::uint8_t {
  kUdp = 0,     // one UDP payload per packet
  kSerial = 1,  // one read() chunk of a serial byte stream (frames may straddle chunks)
  kCan = 2,     // one struct can_frame / canfd_frame
  kCamera = 3,  // one V4L2 frame
  kGpio = 4,    // one GPIO edge event
};

const char* to_string(StreamKind kind);

// A raw device packet as received, before decoding. Non-owning: the bytes live in a pool slot or a
// recording buffer for as long as the view is used.
struct RawPacketView {
  std::uint16_t stream_id = 0;  // index into the profile's stream table
  StreamKind kind = StreamKind::kUdp;
  Time receive_time;            // host CLOCK_MONOTONIC (or the recording's log time on replay)
  std::span<const std::byte> bytes;
};

struct ImuSample {
  Time receive_time;
  std::optional<Time> device_time;
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // sensor frame
  Eigen::Vector3d linear_acceleration_m_s2 = Eigen::Vector3d::Zero();
  std::optional<Eigen::Quaterniond> orientation;  // sensor → local level frame when the device fuses it
};

// Velocity of both tracks of a tracked robot, from motor-controller encoders on CAN.
struct TrackEncoderSample {
  Time receive_time;
  std::optional<Time> device_time;
  double left_velocity_m_s = 0.0;
  double right_velocity_m_s = 0.0;
  std::optional<std::int64_t> left_ticks;
  std::optional<std::int64_t> right_ticks;
};

struct RadarDetection {
  Eigen::Vector3f position_m = Eigen::Vector3f::Zero();  // sensor frame
  float doppler_m_s = 0.0F;
  float snr_db = 0.0F;
  float noise_db = 0.0F;
};

struct RadarDetections {
  Time receive_time;
  std::uint32_t frame_number = 0;
  std::vector<RadarDetection> detections;
};

struct CameraFrame {
  Time receive_time;
  std::optional<Time> device_time;  // V4L2 buffer timestamp (CLOCK_MONOTONIC, start of exposure)
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t fourcc = 0;          // V4L2 pixel format code
  std::uint32_t bytes_per_line = 0;
  std::uint32_t sequence = 0;
  std::vector<std::byte> data;
};

struct GpioEdge {
  enum class Direction : std::uint8_t { kRising, kFalling };
  Time receive_time;
  Time event_time;  // kernel timestamp of the edge
  std::uint32_t line = 0;
  Direction direction = Direction::kRising;
};

}  // namespace cairn
