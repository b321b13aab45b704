#pragma once
// Sends CAN frames as `candump -L` lines ("(1766612345.123456) can0 201#E8030000\n") into a character
// device: the simulator's tracks pty, or the tty of a CAN gateway that turns such lines back into bus
// frames — the transmit side of a can.candump_stream source, for a bus cairnd cannot open with
// SocketCAN. The line's stamp is the wall clock at sending, as candump prints it.
//
// Only a character device is accepted: a FIFO would loop the frames into cairnd's own reader of the
// same path, and a regular file is no bus. Writes are non-blocking; a line is never split: when the
// device takes only part of it, the tail goes out before the next line, and while a tail is pending
// the new frame is refused (counted as not sent), like a CAN controller with a full TX queue. When the
// device goes away (EIO/ENXIO/EBADF: the pty's other side closed), sending fails until the path is
// reopened, attempted at most every 0.5 s.
//
// Errors: the constructor throws std::runtime_error naming the path when it cannot be opened or is
// not a character device (start-up); send() never throws and returns an Error with the reason.
// Thread-safety: one sending thread.

#include <cstdint>
#include <string>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

struct CandumpStreamWriterStats {
  std::uint64_t lines_sent = 0;     // complete lines (a line whose tail was pending counts when it went out)
  std::uint64_t refused = 0;        // device full, tail pending, or device gone
  std::uint64_t reopen_attempts = 0;
};

class CandumpStreamWriter {
 public:
  explicit CandumpStreamWriter(std::string path, std::string interface_name = "can0");

  // Writes the frame's line, stamped `wall_time` (ns since the epoch).
  Result<void> send(const CanFrame& frame, Time wall_time, Time now_monotonic);

  const std::string& path() const { return path_; }
  const CandumpStreamWriterStats& stats() const { return stats_; }

 private:
  void open_or_throw();
  bool flush_tail();

  std::string path_;
  std::string interface_name_;
  UniqueFd fd_;
  std::string line_;
  std::string tail_;
  Time next_reopen_;
  CandumpStreamWriterStats stats_;
};

}  // namespace cairn::drivers
