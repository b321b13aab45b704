#include "cairn/drivers/transport/byte_stream_reader.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <utility>

#include "poll_wait.h"

namespace cairn::drivers {

ByteStreamReader::ByteStreamReader(ByteStreamReaderOptions options)
    : options_(std::move(options)),
      counters_(std::make_unique<TransportCounters>()),
      reopen_(std::make_unique<ReopenCounters>()) {
  const int e = open_path();
  if (e == EISDIR || e == EINVAL) {
    throw std::runtime_error("stream " + options_.path + ": a regular file or directory, not a FIFO, pty or "
                             "character device");
  }
  if (e != 0) throw std::runtime_error(detail::errno_message("stream " + options_.path + ": open()", e));
}

ByteStreamReader::ByteStreamReader(ByteStreamReader&&) noexcept = default;
ByteStreamReader& ByteStreamReader::operator=(ByteStreamReader&&) noexcept = default;
ByteStreamReader::~ByteStreamReader() = default;

ByteStreamReopenCounts ByteStreamReader::reopen_counts() const {
  return {reopen_->attempts.load(std::memory_order_relaxed), reopen_->reopened.load(std::memory_order_relaxed)};
}

int ByteStreamReader::open_path() {
  UniqueFd fd(::open(options_.path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) return errno;
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return errno;
  // A regular file would be read again from its start after every EOF.
  if (!S_ISFIFO(st.st_mode) && !S_ISCHR(st.st_mode)) return S_ISDIR(st.st_mode) ? EISDIR : EINVAL;
  if (S_ISFIFO(st.st_mode)) {
    // Held open for writing too (Linux fifo(7)), a FIFO never reads EOF between writers: a gateway that
    // restarts its `candump -L can0 > FIFO` just continues the stream, with no reopen.
    fd.reset(::open(options_.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!fd.valid()) return errno;
  }
  if (::isatty(fd.get()) != 0) {
    termios tio{};
    if (::tcgetattr(fd.get(), &tio) == 0) {
      ::cfmakeraw(&tio);
      tio.c_cflag |= CLOCAL | CREAD;
      tio.c_cc[VMIN] = 1;
      tio.c_cc[VTIME] = 0;
      ::tcsetattr(fd.get(), TCSANOW, &tio);
    }
    ::tcflush(fd.get(), TCIFLUSH);  // lines queued before we opened carry no usable receive time
  }
  fd_ = std::move(fd);
  return 0;
}

ReceiveResult ByteStreamReader::disconnect(int error_number) {
  fd_.reset();
  counters_->add_disconnect();
  next_reopen_ = monotonic_now() + options_.reopen_interval;
  ReceiveResult result;
  result.status = ReceiveStatus::kDisconnected;
  result.error_number = error_number;
  result.receive_time = monotonic_now();
  return result;
}

ReceiveResult ByteStreamReader::read(std::span<std::byte> buffer, Duration timeout) {
  ReceiveResult result;
  if (!fd_.valid()) {
    const Time now = monotonic_now();
    if (now < next_reopen_) {
      const Duration wait = std::min(timeout, next_reopen_ - now);
      std::this_thread::sleep_for(std::chrono::nanoseconds(wait.ns()));
      counters_->add_timeout();
      return result;  // kTimeout
    }
    reopen_->attempts.fetch_add(1, std::memory_order_relaxed);
    next_reopen_ = now + options_.reopen_interval;
    if (open_path() != 0) {
      counters_->add_timeout();
      return result;
    }
    reopen_->reopened.fetch_add(1, std::memory_order_relaxed);
  }
  using Kind = detail::StreamReadOutcome::Kind;
  const detail::StreamReadOutcome read = detail::read_stream_once(fd_.get(), buffer, timeout);
  switch (read.kind) {
    case Kind::kData:
      result.receive_time = read.receive_time;
      result.status = ReceiveStatus::kOk;
      result.bytes = read.bytes;
      counters_->add_packet(result.bytes);
      return result;
    case Kind::kEndOfFile: return disconnect(0);  // FIFO without writer, tty hung up
    case Kind::kInterrupted:
      counters_->add_interrupted();
      return result;
    case Kind::kReadError:
    case Kind::kInvalid: {
      const int e = read.kind == Kind::kInvalid ? EBADF : read.error_number;
      if (e == EIO || e == ENXIO || e == ENODEV) return disconnect(e);
      counters_->add_os_error();
      result.status = ReceiveStatus::kError;
      result.error_number = e;
      result.receive_time = monotonic_now();
      return result;
    }
    case Kind::kPollError: return result;
    case Kind::kTimeout: break;
  }
  counters_->add_timeout();
  return result;
}

}  // namespace cairn::drivers
