#pragma once
// A tty opened in raw mode (8N1, no flow control, no line discipline processing) delivering read()
// chunks into the caller's buffer. A chunk is whatever the driver had: frames may straddle chunks, so
// the decoder reassembles (StreamKind::kSerial). Each chunk is stamped with monotonic_now() right after
// read() returned; ttys have no kernel receive timestamps.
//
// Threading: one thread reads; write() may be called from the same thread or, for configuration at
// start-up, before the reader starts. counters() may be read from any thread.
// Construction and set_baud_rate() throw std::runtime_error / std::invalid_argument naming the device;
// read() never throws.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

struct SerialPortOptions {
  std::string device_path;            // e.g. /dev/ttyUSB0, /dev/serial/by-id/..., or a pty slave
  int baud_rate = 115200;             // one of supported_serial_baud_rates()
  bool low_latency = true;            // ASYNC_LOW_LATENCY via TIOCSSERIAL; failure is ignored (ptys)
  bool exclusive = true;              // TIOCEXCL: refuse further opens of the tty by other processes
  bool flush_input_on_open = true;    // drop bytes queued before we opened
};

// The baud rates SerialPort accepts, ascending (9600 … 4000000, the termios B* constants).
std::span<const int> supported_serial_baud_rates();

class SerialPort {
 public:
  explicit SerialPort(SerialPortOptions options);
  SerialPort(SerialPort&&) noexcept;
  SerialPort& operator=(SerialPort&&) noexcept;
  ~SerialPort();

  // Waits up to `timeout` for bytes and reads as many as are available, up to buffer.size(). kTimeout
  // (bytes 0) when nothing arrived; kDisconnected on hang-up / EIO (USB adapter unplugged, pty master
  // closed): close and reopen; kError with errno otherwise.
  ReceiveResult read(std::span<std::byte> buffer, Duration timeout);

  // Writes all of `bytes` (configuration commands), waiting up to `timeout` in total for the driver to
  // accept them, then waits for transmission (tcdrain) when `drain` is set. Returns bytes written.
  Result<std::size_t> write(std::span<const std::byte> bytes, Duration timeout, bool drain = true);

  // Changes the line speed (e.g. after telling the device to switch). Throws std::invalid_argument for
  // an unsupported rate, std::runtime_error when tcsetattr fails.
  void set_baud_rate(int baud_rate);

  int fd() const { return fd_.get(); }
  int baud_rate() const { return options_.baud_rate; }
  bool low_latency_enabled() const { return low_latency_enabled_; }
  const std::string& device_path() const { return options_.device_path; }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }

 private:
  SerialPortOptions options_;
  UniqueFd fd_;
  bool low_latency_enabled_ = false;
  std::unique_ptr<TransportCounters> counters_;
};

}  // namespace cairn::drivers
