#pragma once
// Start-up configuration of an Xsens MTi over its serial link (protocols.md §3.6):
//   GoToConfig (wait 0x31, discarding MTData2 still in flight) → SetOutputConfiguration (wait 0xC1,
//   which echoes the applied configuration) → GoToMeasurement (wait 0x11).
// Each command is resent when no acknowledgement arrives within ack_timeout, up to `attempts` sends.
// An Error reply (MID 0x42) fails the step at once with the §3.4 text, e.g.
//   "xsens SetOutputConfiguration: device replied error 33 (0x21): Invalid parameter".
// The link is an XsensByteStream so the sequence can be tested against an emulated device; the live
// implementation wraps cairn::drivers::SerialPort.
//
// Returns Result (the caller, start-up code, turns a failure into an exception). Not thread-safe; run
// it before the reader thread starts. Allocates (start-up path only).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/transport/receive_result.h"
#include "cairn/drivers/transport/serial_port.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_output_configuration.h"

namespace cairn::drivers {

// A bidirectional byte stream to the device.
class XsensByteStream {
 public:
  virtual ~XsensByteStream() = default;
  // Same contract as SerialPort::read: kTimeout with 0 bytes when nothing arrived within `timeout`.
  virtual ReceiveResult read(std::span<std::byte> buffer, Duration timeout) = 0;
  // Writes all of `bytes` within `timeout`; returns the bytes written.
  virtual Result<std::size_t> write(std::span<const std::byte> bytes, Duration timeout) = 0;
};

// XsensByteStream over a SerialPort (not owned; must outlive this object).
class SerialPortByteStream final : public XsensByteStream {
 public:
  explicit SerialPortByteStream(SerialPort& port) : port_(port) {}
  ReceiveResult read(std::span<std::byte> buffer, Duration timeout) override { return port_.read(buffer, timeout); }
  Result<std::size_t> write(std::span<const std::byte> bytes, Duration timeout) override {
    return port_.write(bytes, timeout, /*drain=*/true);
  }

 private:
  SerialPort& port_;
};

struct XsensConfiguratorOptions {
  Duration ack_timeout = Duration::milliseconds(500);    // wait for each acknowledgement, per send
  int attempts = 3;                                      // sends of one command before giving up
  Duration write_timeout = Duration::milliseconds(500);  // for the driver to accept one command
  bool require_applied_equals_requested = true;          // fail when the 0xC1 echo differs from the request
};

struct XsensConfigurationReport {
  std::vector<XsensOutputEntry> applied;  // the configuration the device acknowledged
  int go_to_config_sends = 0;
  int set_output_configuration_sends = 0;
  int go_to_measurement_sends = 0;
  std::uint64_t frames_discarded = 0;  // other frames (MTData2 in flight, WakeUp, …) seen while waiting
};

class XsensConfigurator {
 public:
  explicit XsensConfigurator(XsensByteStream& stream, XsensConfiguratorOptions options = {});

  // The whole sequence. `outputs` may hold at most 32 entries (an empty list disables all output).
  Result<XsensConfigurationReport> configure(std::span<const XsensOutputEntry> outputs);

  // The individual steps (each returns the number of sends it took / the applied configuration).
  Result<int> go_to_config();
  Result<std::vector<XsensOutputEntry>> set_output_configuration(std::span<const XsensOutputEntry> outputs);
  Result<int> go_to_measurement();

  std::uint64_t frames_discarded() const { return frames_discarded_; }

 private:
  struct Reply {
    std::vector<std::byte> payload;
    int sends = 0;
  };
  // Sends `mid` + `payload` and waits for MID + 1 (or Error), resending on timeout.
  Result<Reply> transact(std::uint8_t mid, std::span<const std::byte> payload, const char* name);

  XsensByteStream& stream_;
  XsensConfiguratorOptions options_;
  XbusFrameParser parser_;
  std::uint64_t frames_discarded_ = 0;
  int last_sends_ = 0;  // sends of the last set_output_configuration()
};

}  // namespace cairn::drivers
