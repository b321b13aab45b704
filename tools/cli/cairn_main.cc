// cairn: the offline tool — replay, import captures, inspect recordings, generate demo recordings.
#include <exception>
#include <iostream>

#include "commands.h"
#include "cairn/core/logging.h"

int main(int argc, char** argv) {
  CLI::App app{"cairn — offline tool of the cairn mapping daemon (replay, import, record-info, simulate, decode, map, eval)"};
  app.require_subcommand(1);
  cairn::cli::Action run;
  cairn::cli::add_replay_command(app, run);
  cairn::cli::add_import_command(app, run);
  cairn::cli::add_record_info_command(app, run);
  cairn::cli::add_simulate_command(app, run);
  cairn::cli::add_decode_command(app, run);
  cairn::cli::add_map_command(app, run);
  cairn::cli::add_eval_command(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << "cairn: " << e.what() << "\n";
    return 1;
  }
}
