#include "cairn/daemon/daemon_command_line.h"

#include "cairn/core/logging.h"

namespace cairn::daemon {

void DaemonCommandLine::add_to(CLI::App& app, bool replay_required) {
  app.add_option("--config", options.config, "Robot profile YAML (config/profiles/<name>.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  auto* replay = app.add_option("--replay", options.replay,
                                "Replay this MCAP recording through the decoders instead of opening devices")
                     ->check(CLI::ExistingFile);
  if (replay_required) replay->required();
  auto* rate = app.add_option("--rate", options.rate, "Replay speed as a multiple of recorded time (default 1)")
                   ->check(CLI::PositiveNumber);
  auto* max_speed_flag = app.add_flag("--max-speed", max_speed, "Replay as fast as possible, with back-pressure (no drops)");
  rate->excludes(max_speed_flag);
  app.add_flag("--lockstep", options.lockstep,
               "Replay deterministically: each packet is processed by every stage before the next one "
               "(implies --max-speed); two runs give byte-identical artifacts");
  auto* record = app.add_option("--record", options.record,
                                "Record every raw device stream into this MCAP file (relative: under --output-dir)");
  auto* record_dir = app.add_option("--record-dir", options.record_dir,
                                    "Record into a new time-stamped MCAP file in this folder");
  record->excludes(record_dir);
  app.add_option("--output-dir", options.output_dir, "Folder for every artifact: map, summary, recordings (default .)");
  app.add_option("--duration-s", duration_s, "Stop by itself after this many seconds (live runs)")
      ->check(CLI::PositiveNumber);
  app.add_flag("!--no-map", options.write_map, "Do not write map.ply");
  app.add_option("--save-state", options.save_state,
                 "Save the 3D SLAM state here at shutdown (overrides loop_closure.save_state; loop closure on)");
  app.add_option("--load-state", options.load_state,
                 "Start from this saved 3D SLAM state (overrides loop_closure.load_state; loop closure on)");
  app.add_flag("--localize", options.localize, "Localise in the loaded map instead of extending it");
  app.add_option("--initial-pose", initial_pose,
                 "With --localize: where the robot starts in the map, X_M Y_M [Z_M] YAW_DEG")
      ->expected(3, 4);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off")->capture_default_str();
  app.add_option("--dds-log", options.dds_log,
                 "Write one JSON line per sample the DDS outlet publishes (key fields, CRC-32 of bulk data)")
      ->group("");
  app.add_option("--inject-stall", stall,
                 "Test hook: STAGE:SECONDS makes that thread stop its heartbeat after SECONDS (watchdog tests)")
      ->group("");
}

void DaemonCommandLine::finalize() {
  if (max_speed || options.lockstep) options.rate = 0.0;
  if (duration_s > 0.0) options.run_duration = Duration::seconds(duration_s);
  if (!options.replay && (max_speed || options.lockstep)) {
    throw CLI::ValidationError("--max-speed/--lockstep", "only apply with --replay");
  }
  if (!initial_pose.empty()) {
    if (initial_pose.size() != 3 && initial_pose.size() != 4) {
      throw CLI::ValidationError("--initial-pose", "takes X_M Y_M YAW_DEG or X_M Y_M Z_M YAW_DEG");
    }
    const double z_m = initial_pose.size() == 4 ? initial_pose[2] : 0.0;
    options.initial_pose = std::array<double, 4>{initial_pose[0], initial_pose[1], z_m, initial_pose.back()};
  }
  if (!stall.empty()) {
    const auto colon = stall.rfind(':');
    if (colon == std::string::npos) throw CLI::ValidationError("--inject-stall", "expected STAGE:SECONDS");
    options.stall = StallInjection{stall.substr(0, colon), Duration::seconds(std::stod(stall.substr(colon + 1)))};
  }
  try {
    set_log_level(log_level);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--log-level", e.what());
  }
}

}  // namespace cairn::daemon
