#pragma once
// The command line shared by `cairnd` and `cairn replay`: one definition so the two cannot drift.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cairn/daemon/daemon.h"

namespace cairn::daemon {

struct DaemonCommandLine {
  DaemonOptions options;
  bool max_speed = false;
  std::string log_level = "info";
  std::string stall;          // "STAGE:SECONDS"
  double duration_s = 0.0;
  std::vector<double> initial_pose;  // X Y YAW_DEG or X Y Z YAW_DEG

  // Registers the flags on `app`. With `replay_required` (cairn replay) --replay is mandatory.
  void add_to(CLI::App& app, bool replay_required);
  // Resolves flag combinations into `options`; throws CLI::ValidationError on a bad combination.
  void finalize();
};

}  // namespace cairn::daemon
