#pragma once
// A byte stream read from a path — a FIFO, a pty or another character device (e.g. the simulator's
// candump pty, or `candump -L can0` piped into a FIFO by a CAN gateway) — delivering read() chunks
// into the caller's buffer, each stamped with monotonic_now() right after read() returned (these files
// have no kernel receive timestamps). A tty is put in raw mode (no line discipline) and its stale input
// is flushed on every open, like SerialPort.
//
// The writer going away (EOF, EIO, hang-up: the simulator exited and closed its pty) is reported
// once as kDisconnected; the reader closes the file and reopens the path at most once per
// reopen_interval from then on (a path that is missing meanwhile is a failed attempt, counted), so a
// vanished writer never makes the caller spin. Data resumes with kOk after a successful reopen.
// A FIFO is opened read-write (Linux fifo(7)) so it never reads EOF: writers may come and go (a
// gateway restarting `candump -L can0 > FIFO`) without a disconnect.
//
// Threading: one thread reads; counters() from any thread. Construction throws std::runtime_error
// naming the path when it cannot be opened or is a regular file or directory (which would replay
// from the start on every reopen); read() never throws.

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/transport_counters.h"
#include "cairn/drivers/transport/unique_fd.h"

namespace cairn::drivers {

struct ByteStreamReaderOptions {
  std::string path;                                      // FIFO, pty (or a symlink to one), char device
  Duration reopen_interval = Duration::milliseconds(500);  // between reopen attempts after a disconnect
};

struct ByteStreamReopenCounts {
  std::uint64_t attempts = 0;   // reopen attempts after a disconnect
  std::uint64_t reopened = 0;   // of which succeeded
};

class ByteStreamReader {
 public:
  explicit ByteStreamReader(ByteStreamReaderOptions options);
  ByteStreamReader(ByteStreamReader&&) noexcept;
  ByteStreamReader& operator=(ByteStreamReader&&) noexcept;
  ~ByteStreamReader();

  // Waits up to `timeout` for bytes and reads what is available, up to buffer.size(). kTimeout when
  // nothing arrived (also while closed and waiting to reopen); kDisconnected once per loss of the
  // writer; kError with errno for other failures.
  ReceiveResult read(std::span<std::byte> buffer, Duration timeout);

  bool is_open() const { return fd_.valid(); }
  const std::string& path() const { return options_.path; }
  TransportCountsSnapshot counters() const { return counters_->snapshot(); }
  ByteStreamReopenCounts reopen_counts() const;

 private:
  // Opens the path; the errno of the failure, or 0.
  int open_path();
  ReceiveResult disconnect(int error_number);

  ByteStreamReaderOptions options_;
  UniqueFd fd_;
  Time next_reopen_;
  std::unique_ptr<TransportCounters> counters_;
  struct ReopenCounters {
    std::atomic<std::uint64_t> attempts{0};
    std::atomic<std::uint64_t> reopened{0};
  };
  std::unique_ptr<ReopenCounters> reopen_;
};

}  // namespace cairn::drivers
