#pragma once
// Subcommands of the `cairn` tool. Each registers itself on the app and sets `run` to its action,
// which returns the process exit code.

#include <functional>

#include <CLI/CLI.hpp>

namespace cairn::cli {

using Action = std::function<int()>;

void add_replay_command(CLI::App& app, Action& run);
void add_import_command(CLI::App& app, Action& run);
void add_record_info_command(CLI::App& app, Action& run);
void add_simulate_command(CLI::App& app, Action& run);
void add_decode_command(CLI::App& app, Action& run);
void add_map_command(CLI::App& app, Action& run);
void add_eval_command(CLI::App& app, Action& run);

}  // namespace cairn::cli
