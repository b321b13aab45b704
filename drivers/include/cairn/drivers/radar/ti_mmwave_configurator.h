#pragma once
// Sends a TI mmWave CLI script (ti_mmwave_cli_script.h) over the CLI UART, one line at a time,
// waiting for each reply before the next (protocols.md §5.3). The device echoes the command, prints
// any message and then "Done" on success, or a line starting with "Error" (or "... not recognized
// as a CLI command") on failure; lines starting with "Ignored" (e.g. sensorStop on a stopped sensor)
// are accepted as success. The echo and the prompt ("mmwDemo:/>", unverified) are skipped.
// Stale input is discarded before each command so a late reply cannot be taken for the next one.
//
// Start-up code: blocking, one thread; returns Result with the failing command and the device's
// reply, or a timeout naming the command. No exceptions (the serial port's own errors are mapped).

#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/radar/ti_mmwave_cli_script.h"
#include "cairn/drivers/transport/serial_port.h"

namespace cairn::drivers {

struct TiMmwaveConfiguratorOptions {
  Duration reply_timeout = Duration::milliseconds(1000);  // per command, until "Done"/"Error"
  Duration write_timeout = Duration::milliseconds(500);
  bool stop_on_error = true;  // false: keep sending after an Error reply, report all at the end
};

struct TiMmwaveCommandReply {
  enum class Outcome { kDone, kIgnored, kError, kTimeout };
  std::string command_line;
  Outcome outcome = Outcome::kTimeout;
  std::vector<std::string> reply_lines;  // everything the device printed except echo and prompt
};

struct TiMmwaveConfigureReport {
  std::vector<TiMmwaveCommandReply> replies;  // one per command sent, in order
  bool all_done() const;
};

class TiMmwaveConfigurator {
 public:
  explicit TiMmwaveConfigurator(SerialPort& cli_port, TiMmwaveConfiguratorOptions options = {});

  // Sends one command and waits for its reply.
  TiMmwaveCommandReply send(const TiMmwaveCliCommand& command);

  // Sends every command. Error when a command was rejected or timed out (message names the command
  // and the device reply); `report` (if given) receives the transcript either way.
  Result<void> configure(const std::vector<TiMmwaveCliCommand>& commands, TiMmwaveConfigureReport* report = nullptr);

 private:
  SerialPort& port_;
  TiMmwaveConfiguratorOptions options_;
};

const char* to_string(TiMmwaveCommandReply::Outcome outcome);

}  // namespace cairn::drivers
