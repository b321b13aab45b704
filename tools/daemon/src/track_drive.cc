#include "cairn/daemon/track_drive.h"

#include <pthread.h>
#include <time.h>

#include <stdexcept>

#include <fmt/format.h>

#include "cairn/core/logging.h"
#include "cairn/drivers/can/candump_stream_writer.h"
#include "cairn/drivers/can/track_command_encoder.h"
#include "cairn/drivers/transport/can_socket.h"

namespace cairn::daemon {
namespace {

class SocketCanSender final : public CanFrameSender {
 public:
  explicit SocketCanSender(const SourceOptions& tracks) : socket_(options_for(tracks)), fd_frames_(tracks.can.fd_frames) {}

  Result<void> send(const drivers::CanFrame& frame) override {
    std::array<std::byte, drivers::kCanFdFrameBytes> wire{};
    auto size = drivers::encode_wire_frame(frame, wire);
    if (!size) return size.error();
    if (*size > drivers::kCanFrameBytes && !fd_frames_) return Error{"a CAN FD command frame on a classic CAN socket"};
    const drivers::ReceiveResult r = socket_.send(std::span<const std::byte>(wire.data(), *size));
    if (!r.ok()) return Error{fmt::format("SocketCAN {}: send failed", socket_.interface_name())};
    return {};
  }
  std::string describe() const override { return "SocketCAN " + socket_.interface_name(); }

 private:
  static drivers::CanSocketOptions options_for(const SourceOptions& tracks) {
    drivers::CanSocketOptions o;
    o.interface_name = tracks.can.interface_name;
    o.fd_frames = tracks.can.fd_frames;
    o.error_frames = false;
    // Transmit only: the filter passes nothing but id 0 (NMT), so almost nothing queues unread here.
    o.filters.push_back(drivers::CanIdFilter{0, 0xFFFFFFFFU});
    return o;
  }
  drivers::CanSocket socket_;
  bool fd_frames_;
};

class CandumpSender final : public CanFrameSender {
 public:
  explicit CandumpSender(const SourceOptions& tracks) : writer_(tracks.can.candump_stream_path) {}
  Result<void> send(const drivers::CanFrame& frame) override {
    return writer_.send(frame, realtime_now(), monotonic_now());
  }
  std::string describe() const override { return "candump stream " + writer_.path(); }

 private:
  drivers::CandumpStreamWriter writer_;
};

}  // namespace

std::unique_ptr<CanFrameSender> open_can_frame_sender(const SourceOptions& tracks) {
  try {
    if (tracks.can.is_candump_stream()) return std::make_unique<CandumpSender>(tracks);
    return std::make_unique<SocketCanSender>(tracks);
  } catch (const std::exception& e) {
    throw std::runtime_error("drive: source '" + tracks.name + "': " + e.what());
  }
}

TrackDrive::TrackDrive(const DriveOptions& options, std::unique_ptr<CanFrameSender> sender)
    : options_(options), sender_(std::move(sender)), bus_(sender_->describe()), limiter_(options.limits, monotonic_now()) {
  drivers::validate(options_.command);
}

TrackDrive::~TrackDrive() { join(); }

void TrackDrive::set_setpoint(drivers::BodyTwist twist, Time receive_time) {
  drivers::BodyTwistSample& s = setpoints_.write_slot();
  s.receive_time = receive_time;
  s.device_time.reset();
  s.twist = twist;
  setpoints_.publish();
}

void TrackDrive::start(const std::atomic<bool>& stop) {
  thread_ = std::thread([this, &stop] {
    pthread_setname_np(pthread_self(), "drive");
    run(stop);
  });
}

void TrackDrive::join() {
  if (thread_.joinable()) thread_.join();
}

TrackDriveStats TrackDrive::stats() const {
  TrackDriveStats s;
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.setpoints = setpoint_count_.load(std::memory_order_relaxed);
  s.frames_sent = frames_sent_.load(std::memory_order_relaxed);
  s.send_errors = send_errors_.load(std::memory_order_relaxed);
  s.deadman_cycles = deadman_cycles_.load(std::memory_order_relaxed);
  s.held_cycles = held_cycles_.load(std::memory_order_relaxed);
  s.saturated_cycles = saturated_cycles_.load(std::memory_order_relaxed);
  s.last_left_m_s = last_left_.load(std::memory_order_relaxed);
  s.last_right_m_s = last_right_.load(std::memory_order_relaxed);
  return s;
}

void TrackDrive::send(drivers::TrackSpeeds speeds) {
  auto frames = drivers::encode_track_command(options_.command, speeds);
  if (!frames) {  // non-finite: never forward it, stop instead
    frames = drivers::encode_track_command(options_.command, drivers::TrackSpeeds{});
    if (!frames) return;
  }
  for (std::size_t i = 0; i < frames->count; ++i) {
    if (auto ok = sender_->send(frames->frames[i]); ok) {
      frames_sent_.fetch_add(1, std::memory_order_relaxed);
    } else {
      send_errors_.fetch_add(1, std::memory_order_relaxed);
      failure_log_.warn(*logger("daemon"), "drive: {}: {}", bus_, ok.error().message);
    }
  }
  last_left_.store(speeds.left_m_s, std::memory_order_relaxed);
  last_right_.store(speeds.right_m_s, std::memory_order_relaxed);
}

void TrackDrive::run(const std::atomic<bool>& stop) {
  metrics_.running.store(true);
  const Duration period = Duration::seconds(options_.period_s);
  Time next = monotonic_now();
  bool held = false;
  while (!stop.load(std::memory_order_relaxed)) {
    const Time now = monotonic_now();
    metrics_.beat(now);
    const bool hold = hold_.load(std::memory_order_acquire);
    if (hold != held) {
      limiter_.set_estop(hold);
      held = hold;
    }
    if (const drivers::BodyTwistSample* s = setpoints_.take()) {
      limiter_.set_setpoint(s->twist, s->receive_time);
      setpoint_count_.fetch_add(1, std::memory_order_relaxed);
    }
    const drivers::MotorCommand command = limiter_.step(now);
    if (command.reason == drivers::MotorCommandReason::kDeadman) deadman_cycles_.fetch_add(1, std::memory_order_relaxed);
    if (command.reason == drivers::MotorCommandReason::kEstop) held_cycles_.fetch_add(1, std::memory_order_relaxed);
    if (command.saturated) saturated_cycles_.fetch_add(1, std::memory_order_relaxed);
    send(command.tracks);
    cycles_.fetch_add(1, std::memory_order_relaxed);
    next += period;
    if (next < now) next = now + period;  // overran: never burst to catch up
    const timespec until{static_cast<time_t>(next.ns() / 1'000'000'000), static_cast<long>(next.ns() % 1'000'000'000)};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {
    }
  }
  send(drivers::TrackSpeeds{});  // leave the drives at standstill
  metrics_.running.store(false);
}

}  // namespace cairn::daemon
