#include "cairn/sim/live_emitter.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <system_error>

#include "cairn/core/logging.h"
#include "cairn/drivers/can/can_frame.h"
#include "cairn/drivers/can/candump_log.h"
#include "cairn/drivers/can/candump_stream_splitter.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_output_configuration.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"

namespace cairn::sim {
namespace {
namespace fs = std::filesystem;

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

// MTi-100 output rates: divisors of its 400 Hz internal rate, or "in every message" (protocols.md §3.6).
bool mti100_rate_supported(std::uint16_t rate_hz) {
  return rate_hz == drivers::kXsensRateEveryMessage || (rate_hz > 0 && rate_hz <= 400 && 400 % rate_hz == 0);
}

constexpr std::uint8_t kXsensInvalidParameter = 33;  // §3.4
}  // namespace

struct LiveEmitter::Udp {
  int fd = -1;
  sockaddr_in to{};
  ~Udp() {
    if (fd >= 0) ::close(fd);
  }
};

// One simulated serial device. For an Xsens, also the MTi's command interpreter (frames cairnd writes).
struct LiveEmitter::Pty final : drivers::XbusFrameSink, drivers::CandumpStreamSink {
  std::string source;
  fs::path link;
  std::string slave_path;
  int master = -1;
  int slave_hold = -1;  // kept open so the pty never hangs up between cairnd runs
  bool xsens = false;
  bool candump = false;     // CAN frames as `candump -L` lines
  std::string line;         // candump: the line being written
  std::string unwritten;    // candump: the tail of a line the pty had no room for
  bool config_mode = false;
  std::uint64_t commands = 0;
  drivers::XbusFrameParser parser;
  std::unique_ptr<drivers::CandumpStreamSplitter> incoming;  // candump: lines cairnd writes
  const CanFrameHandler* frame_handler = nullptr;
  Time received_sim_time;
  std::uint64_t frames_received = 0;

  void on_frame(const drivers::CandumpStreamFrame& frame) override {
    ++frames_received;
    if (frame_handler && *frame_handler) (*frame_handler)(received_sim_time, frame.frame);
  }

  ~Pty() override {
    std::error_code ec;
    if (!link.empty() && fs::is_symlink(link, ec) && fs::read_symlink(link, ec) == fs::path(slave_path)) {
      fs::remove(link, ec);
    }
    if (slave_hold >= 0) ::close(slave_hold);
    if (master >= 0) ::close(master);
  }

  void reply(std::uint8_t mid, std::span<const std::byte> payload = {}) {
    const std::vector<std::byte> frame = drivers::make_xbus_frame(mid, payload);
    // A reply is tiny and the pty has room unless nobody has read for seconds; then it is lost, as on
    // a real line, and cairnd's configurator resends.
    (void)!::write(master, frame.data(), frame.size());
  }

  void on_frame(const drivers::XbusFrame& frame) override {
    namespace mid = drivers::xbus_mid;
    ++commands;
    switch (frame.mid) {
      case mid::kGoToConfig:
        config_mode = true;
        reply(mid::kGoToConfigAck);
        return;
      case mid::kGoToMeasurement:
        config_mode = false;
        reply(mid::kGoToMeasurementAck);
        return;
      case mid::kSetOutputConfiguration: {
        const auto entries = drivers::parse_xsens_output_configuration(frame.payload);
        bool ok = entries.has_value();
        if (ok) {
          for (const drivers::XsensOutputEntry& e : *entries) {
            const bool disable_all = e.xdi == 0 && e.rate_hz == 0;
            ok = ok && (disable_all || mti100_rate_supported(e.rate_hz));
          }
        }
        if (!ok) {
          const std::byte code{kXsensInvalidParameter};
          reply(mid::kError, std::span<const std::byte>(&code, 1));
          return;
        }
        // The simulator keeps the scenario's rate and content; the echo is what an MTi applies.
        reply(mid::kOutputConfiguration, frame.payload);
        logger("sim")->info("{}: SetOutputConfiguration with {} entries acknowledged", source, entries->size());
        return;
      }
      default:
        --commands;
        logger("sim")->debug("{}: Xbus message 0x{:02x} ignored", source, frame.mid);
    }
  }
};

// A raw-mode pty whose slave is published as a symlink at `link_path` (profile key `key`); an existing
// symlink there is replaced, any other file is an error.
std::unique_ptr<LiveEmitter::Pty> LiveEmitter::open_pty(const std::string& source_name, const std::string& link_path,
                                                        const char* key) {
  auto p = std::make_unique<Pty>();
  p->source = source_name;
  p->master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (p->master < 0) throw_errno("posix_openpt for " + source_name);
  if (::grantpt(p->master) != 0 || ::unlockpt(p->master) != 0) throw_errno("grantpt/unlockpt for " + source_name);
  char name[128];
  if (::ptsname_r(p->master, name, sizeof(name)) != 0) throw_errno("ptsname for " + source_name);
  p->slave_path = name;
  p->slave_hold = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (p->slave_hold < 0) throw_errno("open " + p->slave_path);
  // Raw line discipline from the start: no echo of cairnd's commands, no CR/LF mapping.
  termios tio{};
  if (::tcgetattr(p->slave_hold, &tio) != 0) throw_errno("tcgetattr " + p->slave_path);
  ::cfmakeraw(&tio);
  if (::tcsetattr(p->slave_hold, TCSANOW, &tio) != 0) throw_errno("tcsetattr " + p->slave_path);
  const fs::path link = link_path;
  if (link.empty()) throw std::runtime_error("source '" + source_name + "' has no " + key);
  const fs::file_status st = fs::symlink_status(link);
  if (fs::exists(st) && !fs::is_symlink(st)) {
    throw std::runtime_error("source '" + source_name + "': " + link.string() +
                             " exists and is not a symlink; not replacing it with the simulator's pty");
  }
  if (fs::is_symlink(st)) fs::remove(link);
  if (link.has_parent_path()) fs::create_directories(link.parent_path());
  fs::create_symlink(p->slave_path, link);
  p->link = link;
  return p;
}

LiveEmitter::LiveEmitter(const daemon::RobotProfile& profile, const daemon::RawStreamTable& streams, Time sim_start,
                         const std::atomic<bool>& stop)
    : streams_(streams), sim_start_(sim_start), stop_(stop) {
  const std::size_t n = streams.streams().size();
  udp_.resize(n);
  pty_.resize(n);
  not_live_.assign(n, false);
  for (const daemon::RawStream& s : streams.streams()) {
    const daemon::SourceOptions& source = profile.sources[s.source_index];
    switch (source.transport) {
      case daemon::TransportKind::kUdp: {
        auto u = std::make_unique<Udp>();
        u->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        if (u->fd < 0) throw_errno("UDP socket for " + s.topic);
        u->to.sin_family = AF_INET;
        u->to.sin_port = htons(s.udp_port);
        u->to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        const std::string& bind = source.udp.bind_address;
        if (bind != "0.0.0.0" && bind != "::" && bind.rfind("127.", 0) != 0) {
          logger("sim")->warn("source '{}' binds {}; the simulator sends to 127.0.0.1 only", source.name, bind);
        }
        udp_[s.id] = std::move(u);
        break;
      }
      case daemon::TransportKind::kSerial: {
        auto p = open_pty(source.name, source.serial.device_path, "serial.device_path");
        p->xsens = source.device == daemon::DeviceKind::kXsensMti;
        pty_[s.id] = std::move(p);
        break;
      }
      case daemon::TransportKind::kCan:
        if (source.can.is_candump_stream()) {
          auto p = open_pty(source.name, source.can.candump_stream_path, "can.candump_stream");
          p->candump = true;
          p->line.reserve(256);
          p->incoming = std::make_unique<drivers::CandumpStreamSplitter>(drivers::CandumpStreamSplitterOptions{});
          p->frame_handler = &can_frame_handler_;
          pty_[s.id] = std::move(p);
          break;
        }
        not_live_[s.id] = true;
        logger("sim")->warn("source '{}' (CAN {}) is not emitted live: no SocketCAN transport without a vcan "
                            "interface; record it with --record instead",
                            source.name, source.can.interface_name);
        break;
      default:
        not_live_[s.id] = true;
        logger("sim")->warn("source '{}' has no live transport in the simulator; not emitted", source.name);
    }
  }
}

LiveEmitter::~LiveEmitter() = default;

void LiveEmitter::start() { host_start_ = monotonic_now(); }

std::vector<std::string> LiveEmitter::describe() const {
  std::vector<std::string> out;
  for (const daemon::RawStream& s : streams_.streams()) {
    if (udp_[s.id]) out.push_back(s.topic + " -> udp 127.0.0.1:" + std::to_string(s.udp_port));
    if (pty_[s.id]) out.push_back(s.topic + " -> " + pty_[s.id]->slave_path + " (symlink " + pty_[s.id]->link.string() + ")");
  }
  return out;
}

void LiveEmitter::serve_pty_input() {
  std::byte buffer[512];
  for (const auto& p : pty_) {
    if (!p) continue;
    for (;;) {
      const ssize_t got = ::read(p->master, buffer, sizeof(buffer));
      if (got <= 0) break;
      const std::span<const std::byte> bytes(buffer, static_cast<std::size_t>(got));
      // An Xsens and a CAN bus are spoken to; bytes written to another device's pty are discarded.
      if (p->xsens) p->parser.feed(bytes, *p);
      if (p->incoming) {
        p->received_sim_time = sim_start_ + (monotonic_now() - host_start_);
        p->incoming->feed(bytes, *p);
      }
    }
  }
  stats_.xsens_commands = 0;
  stats_.can_frames_received = 0;
  stats_.can_lines_rejected = 0;
  for (const auto& p : pty_) {
    if (!p) continue;
    stats_.xsens_commands += p->commands;
    stats_.can_frames_received += p->frames_received;
    if (p->incoming) stats_.can_lines_rejected += p->incoming->stats().rejected_lines();
  }
}

bool LiveEmitter::wait_until(Time until) {
  std::vector<pollfd> fds;
  for (const auto& p : pty_) {
    if (p) fds.push_back(pollfd{p->master, POLLIN, 0});
  }
  for (;;) {
    if (stop_.load(std::memory_order_relaxed)) return false;
    const Time now = monotonic_now();
    if (now >= until) return true;
    // Wake at least every 50 ms so a stop request is seen promptly.
    const std::int64_t wait_ns = std::min<std::int64_t>((until - now).ns(), 50'000'000);
    const timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
    const int ready = ::ppoll(fds.data(), fds.size(), &ts, nullptr);
    if (ready > 0) serve_pty_input();
  }
}

bool LiveEmitter::emit(Time receive_time, std::uint16_t stream_id, std::span<const std::byte> bytes) {
  const Time due = host_start_ + (receive_time - sim_start_);
  if (!wait_until(due)) return false;
  const double lateness_s = (monotonic_now() - due).to_seconds();
  if (lateness_s > 1e-3) ++stats_.late;
  stats_.max_lateness_s = std::max(stats_.max_lateness_s, lateness_s);
  if (not_live_[stream_id]) {
    ++stats_.not_emitted;
    return true;
  }
  if (const Udp* u = udp_[stream_id].get()) {
    const ssize_t sent = ::sendto(u->fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&u->to),
                                  sizeof(u->to));
    if (sent == static_cast<ssize_t>(bytes.size())) ++stats_.sent;
    else ++stats_.dropped;
    return true;
  }
  Pty& p = *pty_[stream_id];
  if (p.xsens && p.config_mode) {  // an MTi in config mode sends no measurement data
    ++stats_.not_emitted;
    return true;
  }
  if (p.candump) {
    write_candump_line(p, bytes);
    return true;
  }
  const ssize_t written = ::write(p.master, bytes.data(), bytes.size());
  if (written == static_cast<ssize_t>(bytes.size())) ++stats_.sent;
  else ++stats_.dropped;
  return true;
}

// One CAN frame as one `candump -L` line stamped with the wall clock, as candump on the robot would
// print it. A line is never split by a full pty: a tail the pty had no room for goes out before the
// next line, and while one is pending new frames are dropped (counted), like an overrun gateway.
void LiveEmitter::write_candump_line(Pty& p, std::span<const std::byte> wire) {
  if (!p.unwritten.empty()) {
    const ssize_t n = ::write(p.master, p.unwritten.data(), p.unwritten.size());
    if (n > 0) p.unwritten.erase(0, static_cast<std::size_t>(n));
    if (!p.unwritten.empty()) {
      ++stats_.dropped;
      return;
    }
  }
  const auto frame = drivers::decode_wire_frame(wire);
  drivers::CandumpRecord record;
  record.timestamp = realtime_now();
  record.interface = "can0";
  p.line.clear();
  if (!frame) {
    ++stats_.dropped;
    return;
  }
  record.frame = *frame;
  if (!drivers::append_candump_line(record, p.line)) {
    ++stats_.dropped;
    return;
  }
  const ssize_t n = ::write(p.master, p.line.data(), p.line.size());
  if (n == static_cast<ssize_t>(p.line.size())) {
    ++stats_.sent;
  } else if (n > 0) {
    p.unwritten.assign(p.line, static_cast<std::size_t>(n), std::string::npos);
    ++stats_.sent;
  } else {
    ++stats_.dropped;
  }
}

}  // namespace cairn::sim
