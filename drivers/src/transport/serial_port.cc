#include "cairn/drivers/transport/serial_port.h"

#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <stdexcept>
#include <utility>

#include "poll_wait.h"

namespace cairn::drivers {
namespace {

struct BaudEntry {
  int rate;
  speed_t code;
};

constexpr std::array<BaudEntry, 18> kBaudTable{{
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
}};

constexpr std::array<int, kBaudTable.size()> kRates = [] {
  std::array<int, kBaudTable.size()> rates{};
  for (std::size_t i = 0; i < kBaudTable.size(); ++i) rates[i] = kBaudTable[i].rate;
  return rates;
}();

speed_t baud_code(int rate, const std::string& device) {
  for (const BaudEntry& e : kBaudTable) {
    if (e.rate == rate) return e.code;
  }
  std::string list;
  for (const BaudEntry& e : kBaudTable) list += (list.empty() ? "" : ", ") + std::to_string(e.rate);
  throw std::invalid_argument("serial port " + device + ": unsupported baud rate " + std::to_string(rate) +
                              " (supported: " + list + ")");
}

void apply_line_settings(int fd, speed_t speed, const std::string& device) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    throw std::runtime_error(detail::errno_message("serial port " + device + ": tcgetattr()", errno));
  }
  ::cfmakeraw(&tio);                      // 8 bits, no parity, no echo, no signals, no CR/LF mapping
  tio.c_cflag |= CLOCAL | CREAD;          // ignore modem lines, enable the receiver
  tio.c_cflag &= ~(CSTOPB | CRTSCTS);     // 1 stop bit, no hardware flow control
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);  // no software flow control
  // With O_NONBLOCK, VMIN=1/VTIME=0 makes read() return what is queued, EAGAIN when nothing is, and
  // 0 only on hang-up, so the three cases stay distinguishable.
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) {
    throw std::runtime_error(detail::errno_message("serial port " + device + ": cfsetspeed()", errno));
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    throw std::runtime_error(detail::errno_message("serial port " + device + ": tcsetattr()", errno));
  }
}

}  // namespace

std::span<const int> supported_serial_baud_rates() { return kRates; }

SerialPort::SerialPort(SerialPortOptions options)
    : options_(std::move(options)), counters_(std::make_unique<TransportCounters>()) {
  const std::string& device = options_.device_path;
  const speed_t speed = baud_code(options_.baud_rate, device);  // reject before touching the device
  fd_.reset(::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd_.valid()) throw std::runtime_error(detail::errno_message("serial port " + device + ": open()", errno));
  if (::isatty(fd_.get()) == 0) {
    throw std::runtime_error("serial port " + device + ": not a terminal device");
  }
  if (options_.exclusive) ::ioctl(fd_.get(), TIOCEXCL);  // best effort
  apply_line_settings(fd_.get(), speed, device);

  if (options_.low_latency) {
    // USB-serial and 8250 drivers honour ASYNC_LOW_LATENCY (no receive batching); ptys do not
    // implement TIOCGSERIAL, so failure is expected there and ignored.
    serial_struct serial{};
    if (::ioctl(fd_.get(), TIOCGSERIAL, &serial) == 0) {
      serial.flags |= ASYNC_LOW_LATENCY;
      low_latency_enabled_ = ::ioctl(fd_.get(), TIOCSSERIAL, &serial) == 0;
    }
  }
  if (options_.flush_input_on_open) ::tcflush(fd_.get(), TCIFLUSH);
}

SerialPort::SerialPort(SerialPort&&) noexcept = default;
SerialPort& SerialPort::operator=(SerialPort&&) noexcept = default;
SerialPort::~SerialPort() = default;

void SerialPort::set_baud_rate(int baud_rate) {
  apply_line_settings(fd_.get(), baud_code(baud_rate, options_.device_path), options_.device_path);
  options_.baud_rate = baud_rate;
}

ReceiveResult SerialPort::read(std::span<std::byte> buffer, Duration timeout) {
  using Kind = detail::StreamReadOutcome::Kind;
  ReceiveResult result;
  const auto finish_error = [&](int e) {
    result.receive_time = monotonic_now();
    result.error_number = e;
    if (e == EIO || e == ENXIO || e == ENODEV) {
      counters_->add_disconnect();
      result.status = ReceiveStatus::kDisconnected;
    } else {
      counters_->add_os_error();
      result.status = ReceiveStatus::kError;
    }
    return result;
  };
  const detail::StreamReadOutcome read = detail::read_stream_once(fd_.get(), buffer, timeout);
  switch (read.kind) {
    case Kind::kData:
      result.receive_time = read.receive_time;
      result.status = ReceiveStatus::kOk;
      result.bytes = read.bytes;
      counters_->add_packet(result.bytes);
      return result;
    case Kind::kEndOfFile: return finish_error(EIO);  // end of file on a tty: hung up
    case Kind::kInterrupted:
      counters_->add_interrupted();
      result.status = ReceiveStatus::kTimeout;
      return result;
    case Kind::kReadError:
    case Kind::kPollError: return finish_error(read.error_number);
    case Kind::kInvalid: return finish_error(EBADF);
    case Kind::kTimeout: break;
  }
  counters_->add_timeout();
  result.status = ReceiveStatus::kTimeout;
  return result;
}

Result<std::size_t> SerialPort::write(std::span<const std::byte> bytes, Duration timeout, bool drain) {
  const Time deadline = monotonic_now() + timeout;
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_.get(), bytes.data() + written, bytes.size() - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      return Error{detail::errno_message("serial port " + options_.device_path + ": write()", errno)};
    }
    const Duration left = deadline - monotonic_now();
    if (left <= Duration()) break;
    pollfd p{fd_.get(), POLLOUT, 0};
    if (detail::poll_for(&p, 1, left) < 0 && errno != EINTR) {
      return Error{detail::errno_message("serial port " + options_.device_path + ": poll()", errno)};
    }
  }
  if (written < bytes.size()) {
    return Error{"serial port " + options_.device_path + ": write timed out after " +
                 std::to_string(written) + " of " + std::to_string(bytes.size()) + " bytes"};
  }
  if (drain && ::tcdrain(fd_.get()) != 0) {
    return Error{detail::errno_message("serial port " + options_.device_path + ": tcdrain()", errno)};
  }
  return written;
}

}  // namespace cairn::drivers
