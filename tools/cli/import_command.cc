#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/pcap/pcap_reader.h"
#include "commands.h"

namespace cairn::cli {
namespace {

struct ImportArguments {
  std::string format;
  std::filesystem::path input;
  std::filesystem::path profile;
  std::filesystem::path output;
};

int import_pcap(const ImportArguments& a) {
  const daemon::RobotProfile profile = daemon::load_robot_profile(a.profile);
  const daemon::RawStreamTable streams(profile);
  auto reader = drivers::PcapReader::open(a.input.string());
  if (!reader) throw std::runtime_error(reader.error().message);
  daemon::RawRecordingWriter writer(a.output, profile, streams, true);

  std::map<std::uint16_t, std::uint64_t> per_port;
  std::map<std::uint16_t, std::uint64_t> unmatched_ports;
  std::uint64_t written = 0;
  std::uint64_t write_failures = 0;
  const Result<void> result = (*reader)->for_each([&](const drivers::UdpDatagram& d) {
    const auto stream = writer.stream_for_udp_port(d.dst_port);
    if (!stream) {
      ++unmatched_ports[d.dst_port];
      return;
    }
    if (writer.write(*stream, d.capture_time, d.payload)) {
      ++written;
      ++per_port[d.dst_port];
    } else {
      ++write_failures;
    }
  });
  writer.close();
  const drivers::PcapStats& s = (*reader)->stats();
  fmt::print("imported {} -> {}\n", a.input.string(), a.output.string());
  fmt::print("  {} frames, {} UDP datagrams ({} reassembled from {} fragments)\n", s.frames, s.datagrams,
             s.reassembled, s.fragments);
  for (const auto& [port, count] : per_port) {
    const auto id = writer.stream_for_udp_port(port);
    fmt::print("  port {:>5} -> {:<20} {} messages\n", port, streams[*id].topic, count);
  }
  for (const auto& [port, count] : unmatched_ports) {
    fmt::print("  port {:>5}: {} datagrams skipped (no stream of profile '{}' listens there)\n", port, count,
               profile.name);
  }
  fmt::print("  skipped frames: {} non-IP, {} non-UDP, {} truncated, {} bad fragments, {} bad headers\n",
             s.skipped_non_ip, s.skipped_non_udp, s.skipped_truncated, s.skipped_bad_fragment, s.skipped_bad_header);
  if (!result) {
    fmt::print(stderr, "cairn import: {} (everything before it was imported)\n", result.error().message);
    return 1;
  }
  if (write_failures > 0) {
    fmt::print(stderr, "cairn import: {} messages could not be written\n", write_failures);
    return 1;
  }
  if (written == 0) {
    fmt::print(stderr, "cairn import: no datagram matched a UDP port of profile '{}'\n", profile.name);
    return 1;
  }
  return 0;
}

}  // namespace

void add_import_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("import", "Turn a capture into a cairn raw recording (MCAP)");
  auto a = std::make_shared<ImportArguments>();
  cmd->add_option("format", a->format, "Capture format: pcap (libpcap or pcapng, Ethernet/SLL/raw IPv4, UDP)")
      ->required()
      ->check(CLI::IsMember({"pcap"}));
  cmd->add_option("file", a->input, "Capture file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--profile", a->profile,
                  "Robot profile whose UDP streams (by destination port) receive the datagrams")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "MCAP file to write")->required();
  cmd->footer("Every UDP datagram whose destination port belongs to a stream of the profile becomes one\n"
              "message on that stream's channel, stamped with its capture time; IPv4 fragments are\n"
              "reassembled. Other traffic is counted and skipped.");
  cmd->callback([a, &run] { run = [a] { return import_pcap(*a); }; });
}

}  // namespace cairn::cli
