// cairnd: the onboard localisation, mapping and exploration daemon. See docs/ARCHITECTURE.md.
#include <CLI/CLI.hpp>

#include "cairn/daemon/daemon.h"
#include "cairn/daemon/daemon_command_line.h"

int main(int argc, char** argv) {
  CLI::App app{"cairnd — onboard localisation and mapping daemon of a rescue robot.\n"
               "Live: opens the profile's devices, records raw streams (--record/--record-dir), builds the map.\n"
               "Replay: feeds a recording through the same decoders (--replay FILE [--rate R|--max-speed] [--lockstep]).\n"
               "Stops cleanly on SIGINT/SIGTERM; speaks sd_notify (READY, STATUS, WATCHDOG) under systemd."};
  cairn::daemon::DaemonCommandLine command_line;
  command_line.add_to(app, false);
  try {
    app.parse(argc, argv);
    command_line.finalize();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return cairn::daemon::run_daemon(command_line.options);
}
