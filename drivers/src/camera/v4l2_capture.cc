#include "cairn/drivers/camera/v4l2_capture.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "cairn/drivers/camera/pixel_format.h"
#include "../transport/poll_wait.h"

namespace cairn::drivers {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r = 0;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

std::string c_string(const __u8* chars, std::size_t capacity) {
  std::size_t n = 0;
  while (n < capacity && chars[n] != 0) ++n;
  return std::string(reinterpret_cast<const char*>(chars), n);
}

std::runtime_error camera_error(const std::string& device, const std::string& what) {
  return std::runtime_error("V4L2 camera " + device + ": " + what);
}

std::runtime_error camera_errno(const std::string& device, const std::string& what, int e) {
  return std::runtime_error(detail::errno_message("V4L2 camera " + device + ": " + what, e));
}

bool is_disconnect(int e) { return e == ENODEV || e == EIO || e == ENXIO; }

}  // namespace

V4l2Capture::V4l2Capture(V4l2CaptureOptions options)
    : options_(std::move(options)), counters_(std::make_unique<TransportCounters>()) {
  const std::string& device = options_.device_path;
  if (options_.pixel_format != kFourccYuyv && options_.pixel_format != kFourccMjpeg) {
    throw camera_error(device, "unsupported pixel format " + fourcc_to_string(options_.pixel_format) +
                                   " (supported: YUYV, MJPG)");
  }
  if (options_.width == 0 || options_.height == 0) throw camera_error(device, "width and height must be positive");
  if (!(options_.frame_rate_hz > 0.0) || !std::isfinite(options_.frame_rate_hz)) {
    throw camera_error(device, "frame_rate_hz must be positive");
  }
  if (options_.buffer_count < 2 || options_.buffer_count > 32) throw camera_error(device, "buffer_count must be 2..32");

  fd_.reset(::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
  if (!fd_.valid()) throw camera_errno(device, "cannot open", errno);
  const int fd = fd_.get();

  v4l2_capability cap{};
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) != 0) {
    if (errno == ENOTTY || errno == EINVAL) throw camera_error(device, "not a V4L2 device (VIDIOC_QUERYCAP unsupported)");
    throw camera_errno(device, "VIDIOC_QUERYCAP", errno);
  }
  driver_ = c_string(cap.driver, sizeof(cap.driver));
  card_ = c_string(cap.card, sizeof(cap.card));
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) {
    if ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) != 0) {
      throw camera_error(device, "multi-planar capture devices are not supported (" + card_ + ")");
    }
    throw camera_error(device, "not a video capture device (" + card_ + ", driver " + driver_ + ")");
  }
  if ((caps & V4L2_CAP_STREAMING) == 0) throw camera_error(device, "does not support streaming I/O (" + card_ + ")");

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = options_.width;
  fmt.fmt.pix.height = options_.height;
  fmt.fmt.pix.pixelformat = options_.pixel_format;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0) throw camera_errno(device, "VIDIOC_S_FMT", errno);
  if (fmt.fmt.pix.pixelformat != options_.pixel_format) {
    throw camera_error(device, "pixel format " + fourcc_to_string(options_.pixel_format) +
                                   " not supported by the camera (driver offered " +
                                   fourcc_to_string(fmt.fmt.pix.pixelformat) + ")");
  }
  width_ = fmt.fmt.pix.width;
  height_ = fmt.fmt.pix.height;
  bytes_per_line_ = fmt.fmt.pix.bytesperline;
  size_image_ = fmt.fmt.pix.sizeimage;

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0) {
    // timeperframe = 1000 / (1000·rate) keeps fractional rates such as 7.5 Hz.
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<__u32>(std::lround(options_.frame_rate_hz * 1000.0));
    if (xioctl(fd, VIDIOC_S_PARM, &parm) != 0) throw camera_errno(device, "VIDIOC_S_PARM", errno);
    const v4l2_fract granted = parm.parm.capture.timeperframe;
    if (granted.numerator != 0) {
      granted_frame_rate_hz_ = static_cast<double>(granted.denominator) / static_cast<double>(granted.numerator);
    }
  }

  try {
    v4l2_requestbuffers req{};
    req.count = options_.buffer_count;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd, VIDIOC_REQBUFS, &req) != 0) {
      if (errno == EINVAL) throw camera_error(device, "memory-mapped streaming not supported");
      throw camera_errno(device, "VIDIOC_REQBUFS", errno);
    }
    if (req.count < 2) throw camera_error(device, "driver granted only " + std::to_string(req.count) + " buffer(s)");
    for (std::uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = i;
      if (xioctl(fd, VIDIOC_QUERYBUF, &buf) != 0) throw camera_errno(device, "VIDIOC_QUERYBUF", errno);
      void* address = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, buf.m.offset);
      if (address == MAP_FAILED) throw camera_errno(device, "mmap of buffer " + std::to_string(i), errno);
      buffers_.push_back({address, buf.length});
    }
    for (std::uint32_t i = 0; i < buffers_.size(); ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = i;
      if (xioctl(fd, VIDIOC_QBUF, &buf) != 0) throw camera_errno(device, "VIDIOC_QBUF", errno);
    }
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd, VIDIOC_STREAMON, &type) != 0) throw camera_errno(device, "VIDIOC_STREAMON", errno);
    streaming_ = true;
  } catch (...) {
    stop_streaming();
    throw;
  }
}

V4l2Capture::V4l2Capture(V4l2Capture&& other) noexcept
    : options_(std::move(other.options_)),
      fd_(std::move(other.fd_)),
      driver_(std::move(other.driver_)),
      card_(std::move(other.card_)),
      width_(other.width_),
      height_(other.height_),
      bytes_per_line_(other.bytes_per_line_),
      size_image_(other.size_image_),
      granted_frame_rate_hz_(other.granted_frame_rate_hz_),
      buffers_(std::exchange(other.buffers_, {})),
      streaming_(std::exchange(other.streaming_, false)),
      counters_(std::move(other.counters_)) {}

V4l2Capture& V4l2Capture::operator=(V4l2Capture&& other) noexcept {
  if (this == &other) return *this;
  stop_streaming();
  options_ = std::move(other.options_);
  fd_ = std::move(other.fd_);
  driver_ = std::move(other.driver_);
  card_ = std::move(other.card_);
  width_ = other.width_;
  height_ = other.height_;
  bytes_per_line_ = other.bytes_per_line_;
  size_image_ = other.size_image_;
  granted_frame_rate_hz_ = other.granted_frame_rate_hz_;
  buffers_ = std::exchange(other.buffers_, {});
  streaming_ = std::exchange(other.streaming_, false);
  counters_ = std::move(other.counters_);
  return *this;
}

V4l2Capture::~V4l2Capture() { stop_streaming(); }

void V4l2Capture::stop_streaming() noexcept {
  const int fd = fd_.get();
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    (void)xioctl(fd, VIDIOC_STREAMOFF, &type);  // also dequeues every buffer
    streaming_ = false;
  }
  for (const MappedBuffer& b : buffers_) ::munmap(b.address, b.length);
  if (!buffers_.empty() && fd >= 0) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    (void)xioctl(fd, VIDIOC_REQBUFS, &req);
  }
  buffers_.clear();
}

ReceiveResult V4l2Capture::next_frame(Duration timeout, const FrameHandler& handler) {
  ReceiveResult result;
  const auto fail = [&](int e) {
    result.receive_time = monotonic_now();
    result.error_number = e;
    if (is_disconnect(e)) {
      counters_->add_disconnect();
      result.status = ReceiveStatus::kDisconnected;
    } else {
      counters_->add_os_error();
      result.status = ReceiveStatus::kError;
    }
    return result;
  };
  pollfd p{fd_.get(), POLLIN, 0};
  const int ready = detail::poll_for(&p, 1, timeout);
  if (ready < 0) {
    if (errno != EINTR) return fail(errno);
    counters_->add_interrupted();
    return result;
  }
  if (ready == 0) {
    counters_->add_timeout();
    return result;
  }
  if ((p.revents & POLLNVAL) != 0) return fail(EBADF);

  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_.get(), VIDIOC_DQBUF, &buf) != 0) {
    if (errno == EAGAIN) {
      counters_->add_timeout();
      return result;
    }
    return fail(errno);  // POLLERR (device gone) shows up here as ENODEV/EIO
  }
  result.receive_time = monotonic_now();
  if (buf.index >= buffers_.size()) return fail(EPROTO);
  const MappedBuffer& mapped = buffers_[buf.index];
  const auto requeue = [&] {
    if (xioctl(fd_.get(), VIDIOC_QBUF, &buf) != 0) return fail(errno);
    return result;
  };
  if ((buf.flags & V4L2_BUF_FLAG_ERROR) != 0 || buf.bytesused > mapped.length) {
    counters_->add_malformed();
    return requeue();
  }
  V4l2FrameView frame;
  frame.bytes = std::span<const std::byte>(static_cast<const std::byte*>(mapped.address), buf.bytesused);
  frame.sequence = buf.sequence;
  frame.buffer_flags = buf.flags;
  frame.receive_time = result.receive_time;
  frame.start_of_exposure = (buf.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if ((buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    frame.device_time = Time::from_ns(static_cast<std::int64_t>(buf.timestamp.tv_sec) * 1000000000 +
                                      static_cast<std::int64_t>(buf.timestamp.tv_usec) * 1000);
  } else {
    counters_->add_clock_fallback();
  }
  handler(frame);
  counters_->add_packet(buf.bytesused);
  result.status = ReceiveStatus::kOk;
  result.bytes = buf.bytesused;
  return requeue();
}

}  // namespace cairn::drivers
