#pragma once
// A V4L2 video-capture device streaming into memory-mapped driver buffers (protocols.md §6.1), using
// the kernel uAPI <linux/videodev2.h> directly (no libv4l2). Construction runs the whole set-up —
// open(O_RDWR|O_NONBLOCK), QUERYCAP (single-planar capture + streaming required), S_FMT, S_PARM,
// REQBUFS (mmap), QUERYBUF+mmap, QBUF all, STREAMON — and the destructor undoes it (STREAMOFF, munmap,
// REQBUFS 0, close). The driver may adjust the size and frame rate: read the granted values back.
//
// next_frame(): poll() up to the timeout, DQBUF one buffer, hand its `bytesused` bytes to the
// handler (zero copy: the span points into the mmap buffer and is valid only during the call), QBUF it
// again. Buffers flagged V4L2_BUF_FLAG_ERROR are requeued without calling the handler and counted as
// malformed.
//
// Timestamps: with V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC (uvcvideo sets it) the buffer timestamp is
// CLOCK_MONOTONIC and becomes V4l2FrameView::device_time; otherwise device_time is empty, the frame is
// stamped with the receive time only, and counters().clock_fallbacks counts it (the caller reports it).
//
// Threading: one thread calls next_frame(); counters() from any thread. Construction throws
// std::runtime_error naming the device ("V4L2 camera /dev/video0: cannot open: No such file or
// directory", not a capture device, unsupported pixel format, ...); next_frame() never throws.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

struct V4l2CaptureOptions {
  std::string device_path;                // /dev/video0, /dev/v4l/by-id/...
  std::uint32_t width = 640;              // requested pixels; the driver may pick the nearest size
  std::uint32_t height = 480;
  std::uint32_t pixel_format = 0;         // kFourccYuyv or kFourccMjpeg (pixel_format.h); others rejected
  double frame_rate_hz = 15.0;            // requested via S_PARM when the driver supports TIMEPERFRAME (> 0)
  std::uint32_t buffer_count = 4;         // mmap buffers requested (the driver may grant 2..count)
};

struct V4l2FrameView {
  std::span<const std::byte> bytes;  // bytesused bytes of the dequeued buffer
  std::uint32_t sequence = 0;        // driver frame counter (gaps = dropped frames)
  std::uint32_t buffer_flags = 0;    // struct v4l2_buffer.flags
  std::optional<Time> device_time;   // buffer timestamp, only when it is CLOCK_MONOTONIC
  bool start_of_exposure = false;    // V4L2_BUF_FLAG_TSTAMP_SRC_SOE (else end of frame)
  Time receive_time;                 // monotonic_now() right after DQBUF
};

class V4l2Capture {
 public:
  using FrameHandler = std::function<void(const V4l2FrameView&)>;

  explicit V4l2Capture(V4l2CaptureOptions options);
  V4l2Capture(V4l2Capture&&) noexcept;
  V4l2Capture& operator=(V4l2Capture&&) noexcept;
  V4l2Capture(const V4l2Capture&) = delete;
  V4l2Capture& operator=(const V4l2Capture&) = delete;
  ~V4l2Capture();

  // Waits up to `timeout` for a frame and passes it to `handler`. kOk (bytes = bytesused) after the
  // handler ran; kTimeout when no frame came (or EINTR, or an error-flagged buffer was dropped);
  // kDisconnected on ENODEV/EIO (camera unplugged); kError with errno otherwise.
  ReceiveResult next_frame(Duration timeout, const FrameHandler& handler);

  int fd() const { return fd_.get(); }
  const std::string& device_path() const { return options_.device_path; }
  const std::string& driver() const { return driver_; }  // QUERYCAP driver, e.g. "uvcvideo"
  const std::string& card() const { return card_; }      // QUERYCAP card, the camera's name
  std::uint32_t width() const { return width_; }         // granted by S_FMT
  std::uint32_t height() const { return height_; }
  std::uint32_t pixel_format() const { return options_.pixel_format; }
  std::uint32_t bytes_per_line() const { return bytes_per_line_; }  // 0 for MJPEG on most drivers
  std::uint32_t size_image() const { return size_image_; }          // largest frame the driver will deliver
  double granted_frame_rate_hz() const { return granted_frame_rate_hz_; }  // 0 when S_PARM is unsupported
  std::size_t buffer_count() const { return buffers_.size(); }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }

 private:
  struct MappedBuffer {
    void* address = nullptr;
    std::size_t length = 0;
  };
  void stop_streaming() noexcept;

  V4l2CaptureOptions options_;
  UniqueFd fd_;
  std::string driver_;
  std::string card_;
  std::uint32_t width_ = 0;
  std::uint32_t height_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t size_image_ = 0;
  double granted_frame_rate_hz_ = 0.0;
  std::vector<MappedBuffer> buffers_;
  bool streaming_ = false;
  std::unique_ptr<TransportCounters> counters_;
};

}  // namespace cairn::drivers
