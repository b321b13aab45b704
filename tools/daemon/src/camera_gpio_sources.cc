#include "cairn/daemon/camera_gpio_sources.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "cairn/core/logging.h"
#include "cairn/drivers/camera/camera_frame_record.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/v4l2_capture.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/drivers/gpio/gpio_line_event_reader.h"

namespace cairn::daemon {
namespace {

constexpr Duration kReceiveTimeout = Duration::milliseconds(20);
constexpr Duration kWarningPeriod = Duration::seconds(10.0);

template <typename Open>
auto with_source_name(const SourceOptions& options, Open&& open) {
  try {
    return open();
  } catch (const std::exception& e) {
    throw std::runtime_error("source '" + options.name + "': " + e.what());
  }
}

class V4l2DeviceSource final : public DeviceSource {
 public:
  V4l2DeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                   SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority),
        capture_(with_source_name(options, [&] { return drivers::V4l2Capture(capture_options(options)); })) {
    const auto log = logger("daemon");
    log->info("source '{}': {} ({}) {}x{} {} at {:.3g} Hz granted, {} buffers", options.name, capture_.card(),
              capture_.driver(), capture_.width(), capture_.height(),
              drivers::fourcc_to_string(capture_.pixel_format()), capture_.granted_frame_rate_hz(),
              capture_.buffer_count());
    if (drivers::kCameraFrameRecordHeaderBytes + capture_.size_image() > fanout.pool().slot_capacity()) {
      log->warn("source '{}': frames up to {} bytes but packet slots hold {}; larger frames are dropped",
                options.name, capture_.size_image(), fanout.pool().slot_capacity());
    }
  }

 private:
  static drivers::V4l2CaptureOptions capture_options(const SourceOptions& options) {
    drivers::V4l2CaptureOptions o;
    o.device_path = options.v4l2.device_path;
    o.width = options.v4l2.width;
    o.height = options.v4l2.height;
    o.frame_rate_hz = options.v4l2.frame_rate_hz;
    const std::optional<std::uint32_t> format = drivers::parse_capture_pixel_format(options.v4l2.pixel_format);
    if (!format) {
      throw std::runtime_error("V4L2 camera " + o.device_path + ": unsupported pixel format '" +
                               options.v4l2.pixel_format + "' (supported: YUYV, MJPG)");
    }
    o.pixel_format = *format;
    return o;
  }

  void run(const std::atomic<bool>& stop) override {
    PacketPool& pool = fanout_.pool();
    std::uint32_t handle = PacketPool::kNil;
    std::size_t record_bytes = 0;  // set by the handler when the frame was written into the slot
    const drivers::V4l2Capture::FrameHandler handler = [&](const drivers::V4l2FrameView& frame) {
      record_bytes = 0;
      if (handle == PacketPool::kNil) return;  // requeued unrecorded: counted below
      const std::span<std::byte> slot = pool.writable(handle);
      if (drivers::kCameraFrameRecordHeaderBytes + frame.bytes.size() > slot.size()) {
        counters_.truncated.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      drivers::CameraFrameRecordHeader h;
      h.fourcc = capture_.pixel_format();
      h.width = capture_.width();
      h.height = capture_.height();
      h.bytes_per_line = capture_.bytes_per_line();
      h.sequence = frame.sequence;
      h.v4l2_buffer_flags = frame.buffer_flags;
      h.payload_bytes = static_cast<std::uint32_t>(frame.bytes.size());
      if (frame.device_time) {
        h.flags |= drivers::CameraFrameRecordFlags::kDeviceTimeMonotonic;
        h.device_time_ns = frame.device_time->ns();
      }
      if (frame.start_of_exposure) h.flags |= drivers::CameraFrameRecordFlags::kStartOfExposure;
      if (!drivers::encode_camera_frame_record_header(h, slot).ok()) return;
      std::memcpy(slot.data() + drivers::kCameraFrameRecordHeaderBytes, frame.bytes.data(), frame.bytes.size());
      record_bytes = drivers::kCameraFrameRecordHeaderBytes + frame.bytes.size();
    };
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      if (handle == PacketPool::kNil) handle = pool.acquire().value_or(PacketPool::kNil);
      const std::uint64_t fallbacks_before = capture_.counters().clock_fallbacks;
      const drivers::ReceiveResult r = capture_.next_frame(kReceiveTimeout, handler);
      if (r.timed_out()) continue;
      if (!r.ok()) {
        counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        errors_log_.warn(*logger("daemon"), "source '{}': V4L2 capture on {} failed: {} (errno {})", options_.name,
                         capture_.device_path(), drivers::to_string(r.status), r.error_number);
        if (r.status == drivers::ReceiveStatus::kDisconnected) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      if (capture_.counters().clock_fallbacks != fallbacks_before) {
        clock_log_.warn(*logger("daemon"),
                        "source '{}': buffer timestamps are not CLOCK_MONOTONIC; frames carry the receive time only",
                        options_.name);
      }
      if (handle == PacketPool::kNil) {
        counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (record_bytes == 0) continue;  // too large for a slot (counted as truncated)
      deliver(handle, stream_ids_[0], r.receive_time, record_bytes, stop);
      handle = PacketPool::kNil;
    }
    if (handle != PacketPool::kNil) {
      pool.publish(handle, 1);
      pool.release(handle);
    }
  }

  drivers::V4l2Capture capture_;
  RateLimitedLog errors_log_{kWarningPeriod};
  RateLimitedLog clock_log_{kWarningPeriod};
};

class GpioDeviceSource final : public DeviceSource {
 public:
  GpioDeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                   SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority),
        reader_(with_source_name(options, [&] { return drivers::GpioLineEventReader(reader_options(options)); })) {
    if (fanout.pool().slot_capacity() < drivers::kGpioEdgeRecordBytes) {
      throw std::runtime_error("source '" + options.name + "': packet slots smaller than a GPIO edge record");
    }
    logger("daemon")->info("source '{}': {} {} edges", options.name,
                           drivers::gpio_line_label(options.gpio.chip, options.gpio.line), options.gpio.edge);
  }

 private:
  static drivers::GpioLineEventReaderOptions reader_options(const SourceOptions& options) {
    drivers::GpioLineEventReaderOptions o;
    o.chip = options.gpio.chip;
    o.line = options.gpio.line;
    o.edges = drivers::parse_gpio_edge_selection(options.gpio.edge);
    o.consumer = "cairnd:" + options.name;
    return o;
  }

  std::uint8_t record_flags() const {
    switch (reader_.event_clock()) {
      case drivers::GpioEventClock::kRealtimeConverted: return drivers::GpioEdgeRecordFlags::kEventTimeFromRealtime;
      case drivers::GpioEventClock::kReceiveTime: return drivers::GpioEdgeRecordFlags::kEventTimeIsReceiveTime;
      case drivers::GpioEventClock::kUnknown:
      case drivers::GpioEventClock::kMonotonic: return 0;
    }
    return 0;
  }

  // Never drops an edge: waits for a free slot (the index pulse is a never_drop source).
  std::uint32_t acquire_slot(const std::atomic<bool>& stop) {
    PacketPool& pool = fanout_.pool();
    bool counted = false;
    while (!stop.load(std::memory_order_relaxed)) {
      if (const std::optional<std::uint32_t> h = pool.acquire()) return *h;
      if (!counted) counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
      counted = true;
      metrics_.beat(monotonic_now());
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return PacketPool::kNil;
  }

  void run(const std::atomic<bool>& stop) override {
    PacketPool& pool = fanout_.pool();
    std::array<GpioEdge, drivers::kGpioMaxEventsPerRead> edges{};
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      const drivers::GpioReadResult r = reader_.read(edges, kReceiveTimeout);
      if (r.status == drivers::ReceiveStatus::kTimeout) continue;
      if (!r.ok()) {
        counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        errors_log_.warn(*logger("daemon"), "source '{}': GPIO read failed: errno {}", options_.name, r.error_number);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      const std::uint8_t flags = record_flags();
      if (flags != 0) {
        clock_log_.warn(*logger("daemon"), "source '{}': GPIO event timestamps are not CLOCK_MONOTONIC (kernel < 5.7?)",
                        options_.name);
      }
      for (std::size_t i = 0; i < r.events; ++i) {
        const std::uint32_t handle = acquire_slot(stop);
        if (handle == PacketPool::kNil) return;
        const drivers::GpioEdgeRecord record{edges[i], flags};
        if (!drivers::encode_gpio_edge_record(record, pool.writable(handle)).ok()) {
          pool.publish(handle, 1);
          pool.release(handle);
          continue;
        }
        deliver(handle, stream_ids_[0], edges[i].receive_time, drivers::kGpioEdgeRecordBytes, stop);
      }
    }
  }

  drivers::GpioLineEventReader reader_;
  RateLimitedLog errors_log_{kWarningPeriod};
  RateLimitedLog clock_log_{kWarningPeriod};
};

}  // namespace

std::unique_ptr<DeviceSource> make_v4l2_device_source(const SourceOptions& options,
                                                      std::vector<std::uint16_t> stream_ids,
                                                      RawPacketFanout& fanout, SourceCounters& counters,
                                                      int realtime_priority) {
  return std::make_unique<V4l2DeviceSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
}

std::unique_ptr<DeviceSource> make_gpio_device_source(const SourceOptions& options,
                                                      std::vector<std::uint16_t> stream_ids,
                                                      RawPacketFanout& fanout, SourceCounters& counters,
                                                      int realtime_priority) {
  return std::make_unique<GpioDeviceSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
}

}  // namespace cairn::daemon
