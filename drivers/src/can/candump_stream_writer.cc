#include "cairn/drivers/can/candump_stream_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "cairn/drivers/can/candump_log.h"

namespace cairn::drivers {
namespace {
constexpr Duration kReopenPeriod = Duration::milliseconds(500);

int open_character_device(const std::string& path, std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = std::strerror(errno);
    return -1;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) {
    ::close(fd);
    error = S_ISFIFO(st.st_mode) ? "a FIFO, which would loop the frames into cairnd's own reader; give a pty or tty"
                                 : "not a character device (a pty or tty)";
    return -1;
  }
  return fd;
}

bool device_gone(int error) { return error == EIO || error == ENXIO || error == EBADF || error == EPIPE; }
}  // namespace

CandumpStreamWriter::CandumpStreamWriter(std::string path, std::string interface_name)
    : path_(std::move(path)), interface_name_(std::move(interface_name)) {
  line_.reserve(128);
  tail_.reserve(128);
  open_or_throw();
}

void CandumpStreamWriter::open_or_throw() {
  std::string error;
  const int fd = open_character_device(path_, error);
  if (fd < 0) throw std::runtime_error("candump stream " + path_ + ": " + error);
  fd_.reset(fd);
}

bool CandumpStreamWriter::flush_tail() {
  while (!tail_.empty()) {
    const ssize_t n = ::write(fd_.get(), tail_.data(), tail_.size());
    if (n <= 0) {
      if (n < 0 && device_gone(errno)) {
        fd_.reset();
        tail_.clear();  // a new reader never sees half a line
      }
      return false;
    }
    tail_.erase(0, static_cast<std::size_t>(n));
  }
  ++stats_.lines_sent;
  return true;
}

Result<void> CandumpStreamWriter::send(const CanFrame& frame, Time wall_time, Time now_monotonic) {
  if (!fd_.valid()) {
    if (now_monotonic < next_reopen_) {
      ++stats_.refused;
      return Error{"candump stream " + path_ + " is closed (reopening every 0.5 s)"};
    }
    next_reopen_ = now_monotonic + kReopenPeriod;
    ++stats_.reopen_attempts;
    std::string error;
    const int fd = open_character_device(path_, error);
    if (fd < 0) {
      ++stats_.refused;
      return Error{"candump stream " + path_ + ": " + error};
    }
    fd_.reset(fd);
  }
  if (!tail_.empty() && !flush_tail()) {
    ++stats_.refused;
    return Error{"candump stream " + path_ + " is full (a line's tail is pending)"};
  }
  CandumpRecord record;
  record.timestamp = wall_time;
  record.interface = interface_name_;
  record.frame = frame;
  line_.clear();
  if (auto ok = append_candump_line(record, line_); !ok) {
    ++stats_.refused;
    return ok.error();
  }
  const ssize_t n = ::write(fd_.get(), line_.data(), line_.size());
  if (n == static_cast<ssize_t>(line_.size())) {
    ++stats_.lines_sent;
    return {};
  }
  if (n > 0) {  // the rest goes first next time; the frame is on its way
    tail_.assign(line_, static_cast<std::size_t>(n), std::string::npos);
    return {};
  }
  const int error = errno;
  ++stats_.refused;
  if (n < 0 && device_gone(error)) {
    fd_.reset();
    next_reopen_ = now_monotonic + kReopenPeriod;
    return Error{"candump stream " + path_ + ": " + std::strerror(error) + " (its other side closed)"};
  }
  return Error{"candump stream " + path_ + ": " + std::strerror(error)};
}

}  // namespace cairn::drivers
