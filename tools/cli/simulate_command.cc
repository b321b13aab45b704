#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/velodyne/vlp16_room_generator.h"
#include "commands.h"

namespace cairn::cli {
namespace {

struct SimulateArguments {
  std::string scene = "vlp16-room";
  std::filesystem::path profile;
  std::filesystem::path output;
  double duration_s = 10.0;
  double rpm = 600.0;
};

int simulate(const SimulateArguments& a) {
  const daemon::RobotProfile profile = daemon::load_robot_profile(a.profile);
  const daemon::RawStreamTable streams(profile);
  daemon::RawRecordingWriter writer(a.output, profile, streams, true);
  drivers::Vlp16RoomGeneratorOptions options;
  options.duration_s = a.duration_s;
  options.rpm = a.rpm;
  std::uint64_t messages = 0;
  std::uint64_t unmatched = 0;
  drivers::Vlp16RoomGenerator::generate(options, [&](Time t, std::uint16_t port, std::span<const std::byte> payload) {
    const auto stream = writer.stream_for_udp_port(port);
    if (!stream) {
      ++unmatched;
      return;
    }
    if (writer.write(*stream, t, payload)) ++messages;
  });
  writer.close();
  if (messages == 0) {
    fmt::print(stderr, "cairn simulate: profile '{}' has no UDP stream on ports {}/{}\n", profile.name,
               options.data_port, options.position_port);
    return 1;
  }
  fmt::print("simulated {} s of a VLP-16 at {:.0f} rpm in a {:.0f} x {:.0f} x {:.0f} m room -> {} ({} packets{})\n",
             a.duration_s, a.rpm, options.room_size_m.x(), options.room_size_m.y(), options.room_size_m.z(),
             a.output.string(), messages, unmatched ? fmt::format(", {} without a stream", unmatched) : "");
  return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("simulate",
                                 "Generate a raw recording from a built-in scene (the bundled demo input)");
  auto a = std::make_shared<SimulateArguments>();
  cmd->add_option("scene", a->scene, "Scene: vlp16-room (a VLP-16 on a static mount in a furnished room)")
      ->check(CLI::IsMember({"vlp16-room"}));
  cmd->add_option("--profile", a->profile, "Robot profile whose UDP streams receive the packets")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "MCAP file to write")->required();
  cmd->add_option("--duration-s", a->duration_s, "Recorded seconds")->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  cmd->add_option("--rpm", a->rpm, "Lidar rotation speed")->check(CLI::Range(300.0, 1200.0))->capture_default_str();
  cmd->footer("Packets are bit-exact VLP-16 strongest-return data packets (754/s) and position packets\n"
              "(1/s) from ray casting; the output is deterministic.");
  cmd->callback([a, &run] { run = [a] { return simulate(*a); }; });
}

}  // namespace cairn::cli
