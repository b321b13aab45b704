// cairn-sim: runs a simulator scenario and records the raw device bytes (the MCAP layout cairnd
// records), or sends them live to cairnd at real time (loopback UDP, ptys), plus the ground-truth base
// pose (TUM; in live mode on the host's CLOCK_MONOTONIC, the clock cairnd stamps with).
//   cairn-sim tools/sim/scenarios/NAME.yaml [--seed N] [--duration S] (--record OUT.mcap | --live)
//             --ground-truth GT.tum [--world-mesh WORLD.obj] [--profile PROFILE.yaml]
//             [--ouster-metadata OUT.json]
//   cairn-sim --print-ouster-metadata MODE   (the OS0-128 metadata JSON the config/ouster files hold)

#include <signal.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cairn/sim/live_emitter.h"
#include "cairn/sim/ouster_simulator.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void request_stop(int) { g_stop.store(true); }

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// --live: real-time pacing until the end of the run, --duration or SIGINT/SIGTERM.
int run_live(const cairn::sim::Scenario& scenario, cairn::sim::Simulation& sim, const std::filesystem::path& ground_truth,
             double ground_truth_rate_hz) {
  struct sigaction action{};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  cairn::sim::LiveEmitter emitter(sim.profile(), sim.streams(), sim.start_time(), g_stop);
  for (const std::string& line : emitter.describe()) fmt::print("  {}\n", line);
  fmt::print("cairn-sim: {} live for {:.2f} s (SIGINT/SIGTERM stops)\n", scenario.name, sim.duration_s());
  std::fflush(stdout);
  const double cpu_start = process_cpu_seconds();
  if (sim.commanded()) {
    emitter.set_can_frame_handler([&sim](cairn::Time t, const cairn::drivers::CanFrame& f) { sim.on_can_frame(t, f); });
    fmt::print("cairn-sim: commanded drive: the tracks follow the RPDO1 target velocities written into the tracks "
               "candump pty; they stop {:.2f} s after the last\n",
               scenario.robot.command_timeout_s);
  }
  emitter.start();
  (void)sim.run(
      [&](cairn::Time t, std::uint16_t stream, std::span<const std::byte> bytes) { emitter.emit(t, stream, bytes); },
      &g_stop);
  const double wall_s = (cairn::monotonic_now() - emitter.host_start()).to_seconds();
  const double cpu_s = process_cpu_seconds() - cpu_start;
  // Simulated t = 0 went out at host_start: the ground truth is on the clock cairnd stamps with.
  sim.trajectory().write_tum(ground_truth, ground_truth_rate_hz, emitter.host_start().to_seconds());
  const cairn::sim::LiveStats& live = emitter.stats();
  fmt::print("cairn-sim: {} live{} after {:.2f} s: {} messages sent, {} dropped, {} not emitted (no live "
             "transport or Xsens in config mode), {} late > 1 ms (max {:.1f} ms), {} Xsens commands answered; "
             "cpu {:.1f}% of one core; ground truth {} (CLOCK_MONOTONIC)\n",
             scenario.name, g_stop.load() ? " stopped by signal" : "", wall_s, live.sent, live.dropped, live.not_emitted,
             live.late, live.max_lateness_s * 1e3, live.xsens_commands, wall_s > 0 ? 100.0 * cpu_s / wall_s : 0.0,
             ground_truth.string());
  if (sim.commanded()) {
    fmt::print("cairn-sim: commanded drive: {} CAN frames received ({} lines rejected), {} track commands, "
               "{} frames not a valid command; {:.2f} m driven\n",
               live.can_frames_received, live.can_lines_rejected, sim.drive_commands(), sim.rejected_drive_frames(),
               sim.trajectory().distance_m());
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cairn-sim: disaster-course simulator emitting real device byte streams"};
  std::filesystem::path scenario_file;
  std::uint64_t seed = 1;
  std::optional<double> duration_s;
  std::filesystem::path record;
  bool live = false;
  std::filesystem::path ground_truth;
  double ground_truth_rate_hz = 200.0;
  std::filesystem::path world_mesh;
  std::optional<std::filesystem::path> profile;
  std::filesystem::path ouster_metadata_out;
  std::string print_ouster_metadata;
  std::string drive;
  app.add_option("scenario", scenario_file, "Scenario YAML (tools/sim/scenarios/NAME.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "Random seed; the same seed gives bit-identical output")->capture_default_str();
  app.add_option("--duration", duration_s, "Simulated seconds (default: the scenario's duration_s)")
      ->check(CLI::Range(0.01, 1e5));
  auto* rec = app.add_option("--record", record, "Write the raw recording (MCAP) here, faster than real time");
  auto* liv = app.add_flag("--live", live, "Send to cairnd live over loopback UDP and a pty at real time");
  rec->excludes(liv);
  app.add_option("--ground-truth", ground_truth, "Write the base_link ground truth (TUM) here");
  app.add_option("--ouster-metadata", ouster_metadata_out,
                 "Write the simulated Ouster's metadata JSON here (default: next to the recording, OUT.ouster.json)");
  app.add_option("--print-ouster-metadata", print_ouster_metadata,
                 "Print the simulated OS0-128 metadata JSON for a mode (1024x10, 2048x10) and exit");
  app.add_option("--ground-truth-rate", ground_truth_rate_hz, "Ground-truth rate, Hz")
      ->check(CLI::Range(100.0, 1000.0))
      ->capture_default_str();
  app.add_option("--world-mesh", world_mesh, "Also write the world as an OBJ mesh (for map accuracy)");
  app.add_option("--drive", drive,
                 "Override the scenario's robot.drive: scripted (its path) or commanded (cairnd's track commands, "
                 "--live only)")
      ->check(CLI::IsMember({"scripted", "commanded"}));
  app.add_option("--profile", profile, "Robot profile overriding the scenario's")->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (!print_ouster_metadata.empty()) {
    try {
      std::cout << cairn::sim::os0_128_metadata_json(print_ouster_metadata);
    } catch (const std::exception& e) {
      fmt::print(stderr, "cairn-sim: {}\n", e.what());
      return 2;
    }
    return 0;
  }
  if (scenario_file.empty() || ground_truth.empty()) {
    fmt::print(stderr, "cairn-sim: give a scenario and --ground-truth GT.tum\n");
    return 2;
  }
  if (record.empty() && !live) {
    fmt::print(stderr, "cairn-sim: give --record OUT.mcap or --live\n");
    return 2;
  }
  try {
    cairn::sim::Scenario scenario = cairn::sim::load_scenario(scenario_file);
    if (!drive.empty()) {
      scenario.robot.drive = drive == "commanded" ? cairn::sim::DriveMode::kCommanded : cairn::sim::DriveMode::kScripted;
    }
    if (scenario.robot.drive == cairn::sim::DriveMode::kCommanded && !live) {
      fmt::print(stderr, "cairn-sim: the commanded drive needs --live (cairnd sends the track commands)\n");
      return 2;
    }
    cairn::sim::SimulationOptions options;
    options.seed = seed;
    options.duration_s = duration_s;
    options.profile = profile;
    const auto wall_start = std::chrono::steady_clock::now();
    cairn::sim::Simulation sim(scenario, options);
    if (live) return run_live(scenario, sim, ground_truth, ground_truth_rate_hz);
    const cairn::sim::RunStats stats = sim.record(record);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    sim.trajectory().write_tum(ground_truth, ground_truth_rate_hz, sim.start_time().to_seconds());
    if (!world_mesh.empty()) scenario.world->write_obj(world_mesh);
    if (!sim.ouster_metadata_path().empty()) {
      // The decoder needs the metadata to read the recording: keep a copy next to it.
      if (ouster_metadata_out.empty()) {
        ouster_metadata_out = std::filesystem::path(record).replace_extension(".ouster.json");
      }
      std::filesystem::copy_file(sim.ouster_metadata_path(), ouster_metadata_out,
                                 std::filesystem::copy_options::overwrite_existing);
      fmt::print("cairn-sim: Ouster metadata {} -> {}\n", sim.ouster_metadata_path().string(),
                 ouster_metadata_out.string());
    }
    fmt::print("cairn-sim: {} ({} triangles) for {:.2f} s with seed {} -> {} ({} messages, {:.1f} MB), "
               "ground truth {} ({:.1f} m driven); {:.2f} s wall, {:.1f}x real time\n",
               scenario.name, scenario.world->triangle_count(), sim.duration_s(), seed, record.string(),
               stats.messages, static_cast<double>(stats.bytes) / 1e6, ground_truth.string(),
               sim.trajectory().distance_m(), wall_s, sim.duration_s() / wall_s);
    for (const auto& s : sim.streams().streams()) {
      if (stats.messages_per_stream[s.id] > 0) {
        fmt::print("  {:<20} {:>8} messages  {:8.1f} /s\n", s.topic, stats.messages_per_stream[s.id],
                   static_cast<double>(stats.messages_per_stream[s.id]) / sim.duration_s());
      }
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "cairn-sim: {}\n", e.what());
    return 1;
  }
  return 0;
}
