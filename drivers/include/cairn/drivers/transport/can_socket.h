#pragma once
// A raw SocketCAN socket (CAN_RAW, protocols.md §4.2) bound to one interface, delivering one frame per
// call as raw bytes into the caller's buffer: a 16-byte struct can_frame (CAN_MTU) or, with fd_frames,
// a 72-byte struct canfd_frame (CANFD_MTU) — can_id/len/data sit at the same offsets in both, so a
// 72-byte buffer receives either. The kernel receive timestamp (SO_TIMESTAMPNS, CLOCK_REALTIME) is
// converted to CLOCK_MONOTONIC.
//
// Error frames (CAN_ERR_FLAG in can_id) are enabled with error_frames, delivered like data frames and
// counted in counters().error_frames.
//
// Threading: one thread receives; send() may be called from another thread (the kernel serialises
// writes on the socket); counters() from any thread. Construction throws std::runtime_error naming the
// interface (missing interface, no SocketCAN support, not a CAN device); receive/send never throw.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

// One CAN_RAW_FILTER entry: a frame passes when (frame_id & mask) == (can_id & mask) (§4.2).
struct CanIdFilter {
  std::uint32_t can_id = 0;
  std::uint32_t mask = 0;
};

struct CanSocketOptions {
  std::string interface_name;         // e.g. "can0", "vcan0"
  bool fd_frames = false;             // CAN_RAW_FD_FRAMES: also receive 72-byte CAN FD frames
  bool error_frames = true;           // CAN_RAW_ERR_FILTER = CAN_ERR_MASK (all error classes)
  bool receive_own_messages = false;  // CAN_RAW_RECV_OWN_MSGS
  bool kernel_timestamps = true;      // SO_TIMESTAMPNS; false stamps monotonic_now() after recv
  std::vector<CanIdFilter> filters;   // empty = receive every frame (the kernel default)
};

inline constexpr std::size_t kCanFrameBytes = 16;    // CAN_MTU
inline constexpr std::size_t kCanFdFrameBytes = 72;  // CANFD_MTU

class CanSocket {
 public:
  explicit CanSocket(CanSocketOptions options);
  CanSocket(CanSocket&&) noexcept;
  CanSocket& operator=(CanSocket&&) noexcept;
  ~CanSocket();

  // Waits up to `timeout` for one frame. kOk with bytes == 16 or 72; kTruncated when the buffer is
  // smaller than the frame; kError with errno EPROTO (counted as malformed) for any other size;
  // kDisconnected on ENETDOWN/ENODEV (interface down or removed).
  ReceiveResult receive(std::span<std::byte> buffer, Duration timeout);

  // Sends one frame (exactly 16 or, with fd_frames, 72 bytes). Non-blocking: kError with EAGAIN/ENOBUFS
  // when the TX queue is full. bytes == frame size on success.
  ReceiveResult send(std::span<const std::byte> frame);

  int fd() const { return fd_.get(); }
  int interface_index() const { return interface_index_; }
  const std::string& interface_name() const { return options_.interface_name; }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }

 private:
  CanSocketOptions options_;
  UniqueFd fd_;
  int interface_index_ = 0;
  std::unique_ptr<TransportCounters> counters_;
};

}  // namespace cairn::drivers
