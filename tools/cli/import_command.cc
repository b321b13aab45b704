#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/pcap/pcap_reader.h"
#include "cairn/drivers/rosbag2/cdr_messages.h"
#include "cairn/drivers/rosbag2/rosbag2_reader.h"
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

// rosbag2 topics by message type: Velodyne scans → the data port's stream, one message per packet
// stamped with the packet stamp; Ouster packets → the lidar (7502) or IMU (7503) stream, stamped with
// the bag's log time (PacketMsg carries no stamp). Topics whose name contains "imu" are IMU packets.
constexpr std::uint16_t kVelodyneDataPort = 2368;
constexpr std::uint16_t kOusterLidarPort = 7502;
constexpr std::uint16_t kOusterImuPort = 7503;

bool is_velodyne_scan(const std::string& type) { return type == "velodyne_msgs/msg/VelodyneScan"; }
bool is_ouster_packet(const std::string& type) {
  return type == "ouster_sensor_msgs/msg/PacketMsg" || type == "ouster_msgs/msg/PacketMsg";
}

int import_rosbag2(const ImportArguments& a) {
  const daemon::RobotProfile profile = daemon::load_robot_profile(a.profile);
  const daemon::RawStreamTable streams(profile);
  auto reader = drivers::Rosbag2Reader::open(a.input);
  if (!reader) throw std::runtime_error(reader.error().message);
  std::vector<std::string> wanted;
  for (const drivers::Rosbag2Topic& t : (*reader)->topics()) {
    if (t.serialization_format != "cdr") continue;
    if (is_velodyne_scan(t.type) || is_ouster_packet(t.type)) wanted.push_back(t.name);
  }
  daemon::RawRecordingWriter writer(a.output, profile, streams, true);
  std::map<std::string, std::uint64_t> packets_per_topic;
  std::map<std::uint16_t, std::uint64_t> per_port;
  std::map<std::uint16_t, std::uint64_t> unmatched_ports;
  std::uint64_t written = 0, write_failures = 0, malformed = 0;
  std::string first_malformed;
  const auto put = [&](std::uint16_t port, Time t, std::span<const std::byte> bytes) {
    const auto stream = writer.stream_for_udp_port(port);
    if (!stream) {
      ++unmatched_ports[port];
      return;
    }
    if (writer.write(*stream, t, bytes)) {
      ++written;
      ++per_port[port];
    } else {
      ++write_failures;
    }
  };
  const auto bad = [&](const drivers::Rosbag2Message& m, const std::string& why) {
    if (malformed++ == 0) first_malformed = fmt::format("{} at {} ns: {}", m.topic->name, m.log_time.ns(), why);
  };
  const Result<void> result = (*reader)->for_each(
      [&](const drivers::Rosbag2Message& m) {
        if (is_velodyne_scan(m.topic->type)) {
          auto scan = drivers::parse_velodyne_scan_cdr(m.data);
          if (!scan) return bad(m, scan.error().message);
          for (const drivers::VelodyneScanPacket& p : scan->packets) put(kVelodyneDataPort, p.stamp, p.data);
          packets_per_topic[m.topic->name] += scan->packets.size();
        } else {
          auto buf = drivers::parse_ouster_packet_msg_cdr(m.data);
          if (!buf) return bad(m, buf.error().message);
          const bool imu = m.topic->name.find("imu") != std::string::npos;
          put(imu ? kOusterImuPort : kOusterLidarPort, m.log_time, *buf);
          ++packets_per_topic[m.topic->name];
        }
      },
      wanted);
  writer.close();
  fmt::print("imported {} -> {}\n", a.input.string(), a.output.string());
  for (const drivers::Rosbag2Topic& t : (*reader)->topics()) {
    const bool used = std::find(wanted.begin(), wanted.end(), t.name) != wanted.end();
    if (used) {
      fmt::print("  topic {} ({}): {} messages, {} packets\n", t.name, t.type, t.message_count, packets_per_topic[t.name]);
    } else {
      fmt::print("  topic {} ({}): {} messages skipped (not a packet type cairn imports)\n", t.name, t.type,
                 t.message_count);
    }
  }
  for (const auto& [port, count] : per_port) {
    const auto id = writer.stream_for_udp_port(port);
    fmt::print("  port {:>5} -> {:<20} {} messages\n", port, streams[*id].topic, count);
  }
  for (const auto& [port, count] : unmatched_ports) {
    fmt::print("  port {:>5}: {} packets skipped (no stream of profile '{}' listens there)\n", port, count,
               profile.name);
  }
  if (!result) {
    fmt::print(stderr, "cairn import: {} (everything before it was imported)\n", result.error().message);
    return 1;
  }
  if (malformed > 0) {
    fmt::print(stderr, "cairn import: {} malformed messages skipped; first: {}\n", malformed, first_malformed);
    return 1;
  }
  if (write_failures > 0) {
    fmt::print(stderr, "cairn import: {} messages could not be written\n", write_failures);
    return 1;
  }
  if (written == 0) {
    fmt::print(stderr, "cairn import: no packet of the bag matched a UDP stream of profile '{}'\n", profile.name);
    return 1;
  }
  return 0;
}

}  // namespace

void add_import_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("import", "Turn a capture into a cairn raw recording (MCAP)");
  auto a = std::make_shared<ImportArguments>();
  cmd->add_option("format", a->format, "Capture format: pcap (libpcap or pcapng, Ethernet/SLL/raw IPv4, UDP) or rosbag2 "
                  "(sqlite3 bag directory or .db3 with velodyne_msgs/VelodyneScan or Ouster PacketMsg topics)")
      ->required()
      ->check(CLI::IsMember({"pcap", "rosbag2"}));
  cmd->add_option("file", a->input, "Capture file (pcap) or bag directory / .db3 file (rosbag2)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--profile", a->profile,
                  "Robot profile whose UDP streams (by destination port) receive the datagrams")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a->output, "MCAP file to write")->required();
  cmd->footer("Every UDP datagram whose destination port belongs to a stream of the profile becomes one\n"
              "message on that stream's channel, stamped with its capture time; IPv4 fragments are\n"
              "reassembled. Other traffic is counted and skipped.\n"
              "rosbag2: every packet of a velodyne_msgs/msg/VelodyneScan becomes one message on the stream\n"
              "of port 2368, stamped with the packet stamp; ouster PacketMsg buffers go to port 7502 (lidar)\n"
              "or 7503 (topics named *imu*), stamped with the bag log time.");
  cmd->callback([a, &run] {
    // pcap keeps CLI::ExistingFile's check (rosbag2 takes a directory too).
    if (a->format == "pcap" && std::filesystem::is_directory(a->input)) {
      throw CLI::ValidationError("file", "File is actually a directory: " + a->input.string());
    }
    run = [a] { return a->format == "rosbag2" ? import_rosbag2(*a) : import_pcap(*a); };
  });
}

}  // namespace cairn::cli
