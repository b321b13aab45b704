#include "cairn/daemon/device_source.h"

#include <stdexcept>

#include "cairn/core/logging.h"
#include "cairn/daemon/camera_gpio_sources.h"
#include "cairn/daemon/candump_stream_source.h"
#include "cairn/daemon/realtime.h"
#include "cairn/drivers/transport/can_socket.h"
#include "cairn/drivers/transport/serial_port.h"
#include "cairn/drivers/transport/udp_receiver_set.h"
#include "cairn/drivers/xsens/xsens_configurator.h"
#include "cairn/drivers/xsens/xsens_mtdata2.h"

namespace cairn::daemon {
namespace {
constexpr Duration kReceiveTimeout = Duration::milliseconds(20);

class UdpDeviceSource final : public DeviceSource {
 public:
  UdpDeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                  SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority),
        receivers_(open_receivers(options)),
        scratch_(fanout.pool().slot_capacity()) {}

 private:
  static drivers::UdpReceiverSet open_receivers(const SourceOptions& options) {
    std::vector<drivers::UdpReceiver> receivers;
    for (const UdpStreamOptions& stream : options.udp.streams) {
      drivers::UdpReceiverOptions o;
      o.bind_address = options.udp.bind_address;
      o.port = stream.port;
      o.receive_buffer_bytes = static_cast<int>(options.udp.receive_buffer_bytes);
      try {
        receivers.emplace_back(o);
      } catch (const std::exception& e) {
        throw std::runtime_error("source '" + options.name + "' stream '" + stream.name + "': " + e.what());
      }
    }
    return drivers::UdpReceiverSet(std::move(receivers));
  }

  void run(const std::atomic<bool>& stop) override {
    PacketPool& pool = fanout_.pool();
    std::uint32_t handle = PacketPool::kNil;
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      if (handle == PacketPool::kNil) handle = pool.acquire().value_or(PacketPool::kNil);
      // No free slot: keep the socket drained into scratch so the kernel buffer does not hold stale data.
      const bool have_slot = handle != PacketPool::kNil;
      const std::span<std::byte> buffer = have_slot ? pool.writable(handle) : std::span<std::byte>(scratch_);
      const drivers::ReceiveResult r = receivers_.receive(buffer, kReceiveTimeout);
      if (r.timed_out()) continue;
      if (r.status == drivers::ReceiveStatus::kTruncated) counters_.truncated.fetch_add(1, std::memory_order_relaxed);
      if (r.status != drivers::ReceiveStatus::kOk && r.status != drivers::ReceiveStatus::kTruncated) {
        counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (!have_slot) {
        counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      deliver(handle, stream_ids_[r.stream_index], r.receive_time, r.bytes, stop);
      handle = PacketPool::kNil;
    }
    if (handle != PacketPool::kNil) {
      pool.publish(handle, 1);
      pool.release(handle);
    }
  }

  drivers::UdpReceiverSet receivers_;
  std::vector<std::byte> scratch_;
};

class SerialDeviceSource final : public DeviceSource {
 public:
  SerialDeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                     SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority), port_(open_port(options)) {
    if (options.device == DeviceKind::kXsensMti && options.xsens.imu_rate_hz > 0) configure_xsens(port_, options);
  }

 private:
  static drivers::SerialPort open_port(const SourceOptions& options) {
    drivers::SerialPortOptions o;
    o.device_path = options.serial.device_path;
    o.baud_rate = static_cast<int>(options.serial.baud_rate);
    try {
      return drivers::SerialPort(o);
    } catch (const std::exception& e) {
      throw std::runtime_error("source '" + options.name + "': " + e.what());
    }
  }

  void run(const std::atomic<bool>& stop) override {
    PacketPool& pool = fanout_.pool();
    const std::size_t chunk = std::min<std::size_t>(options_.serial.read_chunk_bytes, pool.slot_capacity());
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      const std::uint32_t handle = pool.acquire().value_or(PacketPool::kNil);
      if (handle == PacketPool::kNil) {
        // Serial data is never dropped: wait for the consumers to return a slot.
        counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      const drivers::ReceiveResult r = port_.read(pool.writable(handle).first(chunk), kReceiveTimeout);
      if (!r.ok() || r.bytes == 0) {
        if (!r.timed_out()) counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        pool.publish(handle, 1);
        pool.release(handle);
        if (r.status == drivers::ReceiveStatus::kDisconnected) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      deliver(handle, stream_ids_[0], r.receive_time, r.bytes, stop);
    }
  }

  drivers::SerialPort port_;
};

class CanDeviceSource final : public DeviceSource {
 public:
  CanDeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids, RawPacketFanout& fanout,
                  SourceCounters& counters, int realtime_priority)
      : DeviceSource(options, std::move(stream_ids), fanout, counters, realtime_priority), socket_(open_socket(options)) {}

 private:
  static drivers::CanSocket open_socket(const SourceOptions& options) {
    drivers::CanSocketOptions o;
    o.interface_name = options.can.interface_name;
    o.fd_frames = options.can.fd_frames;
    try {
      return drivers::CanSocket(o);
    } catch (const std::exception& e) {
      throw std::runtime_error("source '" + options.name + "': SocketCAN not available: " + e.what());
    }
  }

  void run(const std::atomic<bool>& stop) override {
    PacketPool& pool = fanout_.pool();
    while (!stop.load(std::memory_order_relaxed)) {
      metrics_.beat(monotonic_now());
      const std::uint32_t handle = pool.acquire().value_or(PacketPool::kNil);
      if (handle == PacketPool::kNil) {
        // Encoder frames are never dropped here: wait for the consumers to return a slot (the kernel
        // socket buffer holds the frames meanwhile).
        counters_.pool_exhausted.fetch_add(1, std::memory_order_relaxed);
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      const drivers::ReceiveResult r = socket_.receive(pool.writable(handle), kReceiveTimeout);
      if (r.status == drivers::ReceiveStatus::kTruncated) counters_.truncated.fetch_add(1, std::memory_order_relaxed);
      if (!r.ok()) {
        if (!r.timed_out()) counters_.receive_errors.fetch_add(1, std::memory_order_relaxed);
        pool.publish(handle, 1);
        pool.release(handle);
        if (r.status == drivers::ReceiveStatus::kDisconnected) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        continue;
      }
      deliver(handle, stream_ids_[0], r.receive_time, r.bytes, stop);
    }
  }

  drivers::CanSocket socket_;
};
}  // namespace

std::vector<drivers::XsensOutputEntry> xsens_imu_output_configuration(std::uint16_t imu_rate_hz) {
  using drivers::XsensDataId;
  const auto entry = [](XsensDataId id, std::uint16_t rate) {
    return drivers::XsensOutputEntry{static_cast<std::uint16_t>(id), rate};
  };
  return {entry(XsensDataId::kPacketCounter, drivers::kXsensRateEveryMessage),
          entry(XsensDataId::kSampleTimeFine, drivers::kXsensRateEveryMessage),
          entry(XsensDataId::kQuaternion, imu_rate_hz),
          entry(XsensDataId::kAcceleration, imu_rate_hz),
          entry(XsensDataId::kRateOfTurn, imu_rate_hz),
          entry(XsensDataId::kStatusWord, imu_rate_hz)};
}

drivers::XsensConfigurationReport configure_xsens(drivers::SerialPort& port, const SourceOptions& options) {
  drivers::SerialPortByteStream stream(port);
  drivers::XsensConfiguratorOptions o;
  o.ack_timeout = Duration::seconds(options.xsens.ack_timeout_s);
  o.attempts = options.xsens.attempts;
  drivers::XsensConfigurator configurator(stream, o);
  const std::vector<drivers::XsensOutputEntry> outputs = xsens_imu_output_configuration(options.xsens.imu_rate_hz);
  auto report = configurator.configure(outputs);
  if (!report) {
    throw std::runtime_error("source '" + options.name + "': Xsens configuration on " + options.serial.device_path +
                             " failed: " + report.error().message);
  }
  logger("daemon")->info("source '{}': Xsens configured for {} Hz IMU output ({} / {} / {} sends, {} frames discarded)",
                         options.name, options.xsens.imu_rate_hz, report->go_to_config_sends,
                         report->set_output_configuration_sends, report->go_to_measurement_sends,
                         report->frames_discarded);
  return *report;
}

DeviceSource::DeviceSource(const SourceOptions& options, std::vector<std::uint16_t> stream_ids,
                           RawPacketFanout& fanout, SourceCounters& counters, int realtime_priority)
    : options_(options),
      stream_ids_(std::move(stream_ids)),
      fanout_(fanout),
      counters_(counters),
      metrics_("source." + options.name),
      realtime_priority_(realtime_priority) {}

DeviceSource::~DeviceSource() { join(); }

void DeviceSource::start(const std::atomic<bool>& stop) {
  metrics_.beat(monotonic_now());
  metrics_.running.store(true);
  thread_ = std::thread([this, &stop] {
    if (realtime_priority_ > 0 && !request_realtime_priority(realtime_priority_, options_.name)) {
      realtime_refused_.store(true);
    } else {
      set_thread_name(options_.name);
    }
    run(stop);
    metrics_.running.store(false);
  });
}

void DeviceSource::join() {
  if (thread_.joinable()) thread_.join();
}

void DeviceSource::deliver(std::uint32_t handle, std::uint16_t stream_id, Time receive_time, std::size_t size,
                           const std::atomic<bool>& stop) {
  PacketSlot& slot = fanout_.pool().slot(handle);
  slot.stream_id = stream_id;
  slot.kind = stream_kind_of(options_.transport, options_.device);
  slot.receive_time = receive_time;
  slot.size = static_cast<std::uint32_t>(size);
  counters_.packets.fetch_add(1, std::memory_order_relaxed);
  counters_.bytes.fetch_add(size, std::memory_order_relaxed);
  counters_.last_packet_ns.store(monotonic_now().ns(), std::memory_order_relaxed);
  metrics_.processed.fetch_add(1, std::memory_order_relaxed);
  fanout_.publish(handle, false, stop);
}

std::unique_ptr<DeviceSource> open_device_source(const SourceOptions& options, std::vector<std::uint16_t> stream_ids,
                                                 RawPacketFanout& fanout, SourceCounters& counters,
                                                 int realtime_priority) {
  switch (options.transport) {
    case TransportKind::kUdp:
      return std::make_unique<UdpDeviceSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
    case TransportKind::kSerial:
      return std::make_unique<SerialDeviceSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
    case TransportKind::kCan:
      if (options.can.is_candump_stream()) {
        return make_candump_stream_source(options, std::move(stream_ids), fanout, counters, realtime_priority);
      }
      return std::make_unique<CanDeviceSource>(options, std::move(stream_ids), fanout, counters, realtime_priority);
    case TransportKind::kV4l2:
      return make_v4l2_device_source(options, std::move(stream_ids), fanout, counters, realtime_priority);
    case TransportKind::kGpio:
      return make_gpio_device_source(options, std::move(stream_ids), fanout, counters, realtime_priority);
    case TransportKind::kReplayOnly:
      throw std::runtime_error("source '" + options.name + "' is replay-only; run with --replay FILE");
  }
  throw std::runtime_error("source '" + options.name + "': unknown transport");
}

}  // namespace cairn::daemon
