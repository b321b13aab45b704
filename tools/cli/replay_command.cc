#include <memory>

#include "cairn/daemon/daemon.h"
#include "cairn/daemon/daemon_command_line.h"
#include "commands.h"

namespace cairn::cli {

void add_replay_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand(
      "replay",
      "Replay a raw recording through cairnd's pipeline (same decoders and stages as live) and write the\n"
      "map, summary and any re-recording under --output-dir. Same flags as cairnd; --replay is required.");
  auto command_line = std::make_shared<daemon::DaemonCommandLine>();
  command_line->add_to(*cmd, true);
  cmd->callback([command_line, &run] {
    command_line->finalize();
    run = [command_line] { return daemon::run_daemon(command_line->options); };
  });
}

}  // namespace cairn::cli
