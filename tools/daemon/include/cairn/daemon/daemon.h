#pragma once
// cairnd as a library: builds the pipeline for a robot profile, runs it live or from a recording until
// SIGINT/SIGTERM (or the end of the replay), then drains upstream-first, flushes the recording and the
// map, and writes summary.json. `cairnd` and `cairn replay` are thin command lines over run_daemon().
//
// Threads: one per live device (or one replay thread), one per decoder stage, one mapping stage, one
// recorder; the calling thread supervises (signals, health, sd_notify, watchdog).

#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "cairn/core/time.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct DaemonOptions {
  std::filesystem::path config;                     // robot profile YAML
  std::optional<std::filesystem::path> replay;      // replay this recording instead of opening devices
  double rate = 1.0;                                // replay speed; 0 = max speed
  bool lockstep = false;                            // replay deterministically (implies max speed)
  std::optional<std::filesystem::path> record;      // record raw streams here (relative: under output_dir)
  std::optional<std::filesystem::path> record_dir;  // or into a time-stamped file in this folder
  std::filesystem::path output_dir = ".";           // every artifact goes here
  std::optional<Duration> run_duration;             // stop by itself after this long (live)
  bool write_map = true;
  bool print_summary = true;                        // human summary on stdout at the end
  std::optional<StallInjection> stall;              // test hook (see StallInjection)
  std::optional<std::filesystem::path> dds_log;     // DDS outlet: JSON line per published sample (tests)
  // Overrides of the profile's loop_closure state keys (as `cairn map` spells them); any of them turns
  // loop closure on. Relative paths: to the working directory.
  std::optional<std::filesystem::path> save_state;
  std::optional<std::filesystem::path> load_state;
  bool localize = false;
  std::optional<std::array<double, 4>> initial_pose;  // x_m, y_m, z_m, yaw_deg
};

// Returns the process exit code: 0 after a clean stop, 1 on a start-up error (already logged; e.g. a
// load_state file that is missing or corrupt, or --localize without a map).
int run_daemon(const DaemonOptions& options);

// Raised by run_daemon's signal handling; exposed so tests can stop an in-process daemon.
void request_daemon_stop();

}  // namespace cairn::daemon
