// cairn-station: a ground-station tool on Cyclone DDS for a robot running cairnd.
//   topics           what the robot offers (topic, type, writers, QoS, measured rate and bandwidth;
//                    --json for a JSON array)
//   echo TOPIC       print each sample of a ROS topic (/points, /map/points, /tf_static, /cairn/status,
//                    /camera/<name>/compressed, ...)
//                    as one JSON line (bulk data as size + CRC-32)
//   status           live one-screen view of /cairn/status
//   command KIND ... send a cairn_msgs/Command and wait for its CommandAck (exit 0 accepted, 2 refused, 3 no ack)
//   save-map DIR     wait for the latest /map/points and write DIR/map.ply + DIR/map.png (top view), then
//                    the latest /map (OccupancyGrid) as DIR/occupancy.png + occupancy.yaml (map_server)
// Exit code 1: usage or DDS start-up error.

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cairn/core/time.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/publication_discovery.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/sequence_view.h"
#include "cairn/idl/dds/topic.h"
#include "cairn/idl/dds/writer.h"
#include "cairn_msgs/msg/Command.h"
#include "geometry_msgs/msg/Twist.h"
#include "cairn/daemon/occupancy_image.h"
#include "cairn/mapping/point_cloud_ply.h"
#include "station_messages.h"
#include "topic_rate_meter.h"

namespace dds = cairn::idl::dds;
using cairn::Duration;
using cairn::monotonic_now;
using cairn::Time;

namespace {

struct CommonOptions {
  std::uint32_t domain_id = 0;
  std::string config;  // Cyclone XML file
  double timeout_s = 10.0;
  std::uint64_t count = 0;  // echo/status: stop after this many samples (0 = until timeout/forever)
};

dds::ParticipantOptions participant_options(const CommonOptions& o) {
  dds::ParticipantOptions p;
  p.domain_id = o.domain_id;
  if (!o.config.empty()) p.config = "file://" + std::filesystem::absolute(o.config).string();
  return p;
}

std::string dds_name(const std::string& ros_topic) {
  if (ros_topic.rfind("rt/", 0) == 0) return ros_topic;
  return "rt" + (ros_topic.front() == '/' ? ros_topic : "/" + ros_topic);
}

// Reads samples of type T on `topic` until `count` arrived or `timeout_s` passed (0: forever).
// Subscribes with the QoS the ROS tools would pick for cairnd's writer of that topic.
template <typename T, typename F>
std::uint64_t read_samples(const dds::Participant& participant, const std::string& topic,
                           const dds_topic_descriptor_t& descriptor, const dds::QosSettings& qos,
                           const CommonOptions& o, F&& on_sample) {
  dds::Topic t(participant, topic, descriptor);
  dds::Reader reader(t, qos);
  const Time deadline = o.timeout_s > 0 ? monotonic_now() + Duration::seconds(o.timeout_s) : Time::max();
  std::uint64_t n = 0;
  while (monotonic_now() < deadline && (o.count == 0 || n < o.count)) {
    if (!reader.wait(Duration::milliseconds(100))) continue;
    reader.take_each<T>([&](const T& s) {
      if (o.count == 0 || n < o.count) {
        on_sample(s);
        ++n;
      }
    });
  }
  return n;
}

template <typename T>
int echo_as(const dds::Participant& p, const std::string& topic, const dds_topic_descriptor_t& d,
            const dds::QosSettings& qos, const CommonOptions& o) {
  const std::uint64_t n = read_samples<T>(p, topic, d, qos, o, [&](const T& s) {
    nlohmann::json j = cairn::station::to_json(s);
    j["topic"] = topic;
    std::cout << j.dump() << std::endl;
  });
  return n > 0 ? 0 : 3;
}

int run_echo(const CommonOptions& o, const std::string& ros_topic) {
  dds::Participant p(participant_options(o));
  const std::string topic = dds_name(ros_topic);
  if (topic == "rt/points") {
    return echo_as<sensor_msgs_msg_dds__PointCloud2_>(p, topic, sensor_msgs_msg_dds__PointCloud2__desc,
                                                      dds::sensor_data_profile(), o);
  }
  if (topic == "rt/map/points") {
    return echo_as<sensor_msgs_msg_dds__PointCloud2_>(p, topic, sensor_msgs_msg_dds__PointCloud2__desc,
                                                      dds::latched_profile(1), o);
  }
  if (topic == "rt/tf_static") {
    return echo_as<tf2_msgs_msg_dds__TFMessage_>(p, topic, tf2_msgs_msg_dds__TFMessage__desc, dds::latched_profile(100),
                                                 o);
  }
  if (topic == "rt/cairn/status") {
    return echo_as<cairn_msgs_msg_dds__Status_>(p, topic, cairn_msgs_msg_dds__Status__desc, dds::default_profile(), o);
  }
  if (topic == "rt/cairn/command_ack") {
    return echo_as<cairn_msgs_msg_dds__CommandAck_>(p, topic, cairn_msgs_msg_dds__CommandAck__desc,
                                                    dds::default_profile(), o);
  }
  if (topic == "rt/odom" || topic == "rt/odom/lidar") {
    return echo_as<nav_msgs_msg_dds__Odometry_>(p, topic, nav_msgs_msg_dds__Odometry__desc, dds::default_profile(), o);
  }
  if (topic == "rt/imu") {
    return echo_as<sensor_msgs_msg_dds__Imu_>(p, topic, sensor_msgs_msg_dds__Imu__desc, dds::sensor_data_profile(), o);
  }
  if (topic.starts_with("rt/camera/") && topic.ends_with("/compressed")) {
    return echo_as<sensor_msgs_msg_dds__CompressedImage_>(p, topic, sensor_msgs_msg_dds__CompressedImage__desc,
                                                          dds::sensor_data_profile(), o);
  }
  std::cerr << "cairn-station: don't know the type of " << ros_topic
            << " (known: /points /map/points /tf_static /cairn/status /cairn/command_ack /odom /odom/lidar /imu"
               " /camera/<name>/compressed)\n";
  return 1;
}

std::string reliability_name(dds::Reliability r) { return r == dds::Reliability::kReliable ? "reliable" : "best_effort"; }
std::string durability_name(dds::Durability d) {
  return d == dds::Durability::kTransientLocal ? "transient_local" : "volatile";
}

std::string bandwidth_text(double bytes_per_s) {
  if (bytes_per_s >= 1e6) return fmt::format("{:.2f} MB/s", bytes_per_s / 1e6);
  return fmt::format("{:.1f} kB/s", bytes_per_s / 1e3);
}

// Lists what other participants publish; with measure_s > 0 also each known topic's rate and bandwidth.
int run_topics(const CommonOptions& o, double measure_s, bool as_json) {
  dds::Participant p(participant_options(o));
  const auto found = dds::discover_publications(p, Duration::seconds(o.timeout_s > 0 ? std::min(o.timeout_s, 3.0) : 3.0));
  const std::vector<cairn::station::OfferedTopic> topics = cairn::station::offered_topics(found);
  std::vector<std::optional<cairn::station::TopicTraffic>> traffic(topics.size());
  if (measure_s > 0.0) traffic = cairn::station::measure_topic_traffic(p, topics, Duration::seconds(measure_s));
  nlohmann::json listed = nlohmann::json::array();
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const auto& t = topics[i];
    const std::string ros = t.dds_name.starts_with("rt/") ? t.dds_name.substr(2) : t.dds_name;
    const auto& m = traffic[i];
    if (as_json) {
      nlohmann::json j = {{"topic", ros},
                          {"dds_topic", t.dds_name},
                          {"type", t.type_name},
                          {"writers", t.writers},
                          {"reliability", reliability_name(t.reliability)},
                          {"durability", durability_name(t.durability)},
                          {"measured_s", m ? measure_s : 0.0},
                          {"samples", nullptr},
                          {"rate_hz", nullptr},
                          {"bytes_per_s", nullptr}};
      if (m) {
        j["samples"] = m->samples;
        j["rate_hz"] = m->rate_hz;
        j["bytes_per_s"] = m->bytes_per_s;
      }
      listed.push_back(std::move(j));
      continue;
    }
    const std::string qos = reliability_name(t.reliability) + " " + durability_name(t.durability);
    fmt::print("{:<24} {:<42} {} writer{:<2} {:<27} {:>10} {:>12}\n", ros, t.type_name, t.writers,
               t.writers == 1 ? "" : "s", qos, m ? fmt::format("{:.1f} Hz", m->rate_hz) : "-",
               m ? bandwidth_text(m->bytes_per_s) : "-");
  }
  if (as_json) std::cout << listed.dump(2) << std::endl;
  return topics.empty() ? 3 : 0;
}

int run_status(const CommonOptions& o, bool once) {
  dds::Participant p(participant_options(o));
  CommonOptions opt = o;
  if (once) opt.count = 1;
  const std::uint64_t n = read_samples<cairn_msgs_msg_dds__Status_>(
      p, "rt/cairn/status", cairn_msgs_msg_dds__Status__desc, dds::default_profile(), opt,
      [&](const cairn_msgs_msg_dds__Status_& s) {
        if (!once) std::cout << "\x1b[2J\x1b[H";
        std::cout << cairn::station::status_screen(s) << std::flush;
      });
  return n > 0 ? 0 : 3;
}

struct CommandArgs {
  std::string kind;
  std::string mode;
  std::vector<double> waypoint;  // x y [z [yaw_deg]]
  std::string frame = "map";
  std::string segment;
  std::int32_t priority = 0;
  double coverage_fraction = 0.9;
  double coverage_resolution_m = 0.1;
  double coverage_max_range_m = 10.0;
  std::string sender = "cairn-station";
};

int run_command(const CommonOptions& o, const CommandArgs& a) {
  static const std::map<std::string, std::uint8_t> kKinds = {
      {"set-mode", cairn_msgs_msg_dds__Command_Constants_SET_MODE_},
      {"pause", cairn_msgs_msg_dds__Command_Constants_PAUSE_},
      {"resume", cairn_msgs_msg_dds__Command_Constants_RESUME_},
      {"goto", cairn_msgs_msg_dds__Command_Constants_GOTO_WAYPOINT_},
      {"segment-priority", cairn_msgs_msg_dds__Command_Constants_SET_SEGMENT_PRIORITY_},
      {"coverage", cairn_msgs_msg_dds__Command_Constants_SET_COVERAGE_}};
  const auto kind = kKinds.find(a.kind);
  if (kind == kKinds.end()) {
    std::cerr << "cairn-station: unknown command " << a.kind << "\n";
    return 1;
  }
  dds::Participant p(participant_options(o));
  dds::Topic command_topic(p, "rt/cairn/command", cairn_msgs_msg_dds__Command__desc);
  dds::Topic ack_topic(p, "rt/cairn/command_ack", cairn_msgs_msg_dds__CommandAck__desc);
  dds::Reader acks(ack_topic, dds::default_profile());
  dds::Writer writer(command_topic, dds::default_profile());
  const Time deadline = monotonic_now() + Duration::seconds(o.timeout_s);
  // A command written before the robot's reader matched would be lost (volatile): wait for the match.
  while (writer.matched_readers() == 0 || acks.matched_writers() == 0) {
    if (monotonic_now() >= deadline) {
      std::cerr << "cairn-station: no cairnd answered on rt/cairn/command within " << o.timeout_s << " s\n";
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  cairn_msgs_msg_dds__Command_ c{};
  const Time now = cairn::realtime_now();
  c.header.stamp = {static_cast<std::int32_t>(now.ns() / 1000000000), static_cast<std::uint32_t>(now.ns() % 1000000000)};
  c.header.frame_id = dds::string_view_of(a.frame);
  c.command_id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
  c.sender = dds::string_view_of(a.sender);
  c.kind = kind->second;
  c.mode = dds::string_view_of(a.mode);
  c.waypoint.orientation.w = 1.0;
  if (a.waypoint.size() >= 2) {
    c.waypoint.position.x = a.waypoint[0];
    c.waypoint.position.y = a.waypoint[1];
    if (a.waypoint.size() >= 3) c.waypoint.position.z = a.waypoint[2];
    if (a.waypoint.size() >= 4) {
      const double half = a.waypoint[3] * 3.14159265358979323846 / 360.0;
      c.waypoint.orientation.z = std::sin(half);
      c.waypoint.orientation.w = std::cos(half);
    }
  }
  c.segment_id = dds::string_view_of(a.segment);
  c.priority = a.priority;
  c.coverage_fraction = a.coverage_fraction;
  c.coverage_resolution_m = a.coverage_resolution_m;
  c.coverage_max_range_m = a.coverage_max_range_m;
  // Retransmitted until acknowledged: matching is not symmetric, so cairnd may not know this writer yet
  // when the first sample goes out. cairnd answers a repeated command_id with its first ack.
  int result = 3;
  Time next_write = monotonic_now();
  while (result == 3 && monotonic_now() < deadline) {
    if (monotonic_now() >= next_write) {
      if (auto r = writer.write(c); !r.ok()) {
        std::cerr << "cairn-station: write failed: " << r.error().message << "\n";
        return 1;
      }
      next_write = monotonic_now() + Duration::milliseconds(500);
    }
    if (!acks.wait(Duration::milliseconds(100))) continue;
    acks.take_each<cairn_msgs_msg_dds__CommandAck_>([&](const cairn_msgs_msg_dds__CommandAck_& ack) {
      if (ack.command_id != c.command_id) return;
      std::cout << cairn::station::to_json(ack).dump() << std::endl;
      result = ack.result == cairn_msgs_msg_dds__CommandAck_Constants_ACCEPTED_ ? 0 : 2;
    });
  }
  if (result == 3) std::cerr << "cairn-station: no acknowledgement within " << o.timeout_s << " s\n";
  return result;
}

int run_save_map(const CommonOptions& o, const std::filesystem::path& dir) {
  dds::Participant p(participant_options(o));
  CommonOptions opt = o;
  opt.count = 1;
  int rc = 3;
  read_samples<sensor_msgs_msg_dds__PointCloud2_>(
      p, "rt/map/points", sensor_msgs_msg_dds__PointCloud2__desc, dds::latched_profile(1), opt,
      [&](const sensor_msgs_msg_dds__PointCloud2_& cloud) {
        std::filesystem::create_directories(dir);
        const std::vector<cairn::mapping::VoxelPoint> points = cairn::station::cloud_points(cloud);
        cairn::mapping::write_ply_binary(dir / "map.ply", points);
        std::cout << "wrote " << (dir / "map.ply").string() << " (" << points.size() << " points, frame "
                  << (cloud.header.frame_id ? cloud.header.frame_id : "") << ")\n";
        if (!points.empty()) {
          const cairn::station::TopViewImage v = cairn::station::write_top_view_png(points, dir / "map.png");
          std::cout << "wrote " << (dir / "map.png").string() << " (" << v.width << "x" << v.height << " px, "
                    << v.resolution_m << " m/px, " << v.occupied_cells << " occupied, lower-left corner at "
                    << v.origin_xy.x() << ", " << v.origin_xy.y() << ")\n";
        }
        rc = 0;
      });
  if (rc == 3) {
    std::cerr << "cairn-station: no /map/points within " << o.timeout_s << " s\n";
    return rc;
  }
  // The grid is latched next to the cloud; a robot with dds.occupancy_grid off has none.
  opt.timeout_s = std::min(o.timeout_s > 0.0 ? o.timeout_s : 3.0, 3.0);
  bool grid = false;
  read_samples<nav_msgs_msg_dds__OccupancyGrid_>(
      p, "rt/map", nav_msgs_msg_dds__OccupancyGrid__desc, dds::latched_profile(1), opt,
      [&](const nav_msgs_msg_dds__OccupancyGrid_& g) {
        const cairn::mapping::OccupancySlice slice = cairn::station::occupancy_slice(g);
        if (slice.width == 0) return;
        cairn::daemon::write_occupancy_image(slice, dir, "occupancy");
        std::cout << "wrote " << (dir / "occupancy.png").string() << " + occupancy.yaml (" << slice.width << "x"
                  << slice.height << " cells of " << slice.resolution_m << " m, " << slice.occupied_cells
                  << " occupied, " << slice.free_cells << " free, origin " << slice.origin_m.x() << ", "
                  << slice.origin_m.y() << ")\n";
        grid = true;
      });
  if (!grid) std::cout << "no /map occupancy grid within " << opt.timeout_s << " s (dds.occupancy_grid off?)\n";
  return rc;
}

// Teleop: rt/cmd_vel (geometry_msgs/Twist) at `rate_hz` for `duration_s`, then zero a few times. The
// robot's drive stops by itself after its dead-man timeout if the stream ends without the zeros.
struct DriveArgs {
  double linear_m_s = 0.0;
  double angular_rad_s = 0.0;
  double duration_s = 1.0;
  double rate_hz = 10.0;
};

int run_drive(const CommonOptions& o, const DriveArgs& a) {
  dds::Participant p(participant_options(o));
  dds::Topic topic(p, "rt/cmd_vel", geometry_msgs_msg_dds__Twist__desc);
  dds::Writer writer(topic, dds::default_profile());
  const Time deadline = monotonic_now() + Duration::seconds(o.timeout_s);
  while (writer.matched_readers() == 0) {
    if (monotonic_now() >= deadline) {
      std::cerr << "cairn-station: no robot subscribes rt/cmd_vel within " << o.timeout_s
                << " s (a profile with drive: and dds.velocity_commands)\n";
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto write = [&](double linear, double angular) {
    geometry_msgs_msg_dds__Twist_ t{};
    t.linear.x = linear;
    t.angular.z = angular;
    return writer.write(t).ok();
  };
  const Duration period = Duration::seconds(1.0 / a.rate_hz);
  const Time start = monotonic_now();
  const Time end = start + Duration::seconds(a.duration_s);
  std::uint64_t sent = 0;
  for (Time next = start; next < end; next += period) {
    std::this_thread::sleep_for(std::chrono::nanoseconds((next - monotonic_now()).ns()));
    if (!write(a.linear_m_s, a.angular_rad_s)) {
      std::cerr << "cairn-station: write on rt/cmd_vel failed\n";
      return 1;
    }
    ++sent;
  }
  for (int i = 0; i < 3; ++i) {
    (void)write(0.0, 0.0);
    std::this_thread::sleep_for(std::chrono::nanoseconds(period.ns()));
  }
  fmt::print("cairn-station: {} setpoints ({:.3f} m/s, {:.3f} rad/s) over {:.2f} s on /cmd_vel, then zero\n", sent,
             a.linear_m_s, a.angular_rad_s, a.duration_s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cairn-station: talk to a robot running cairnd over DDS (Cyclone)"};
  CommonOptions o;
  app.add_option("--domain", o.domain_id, "DDS domain id (the robot profile's dds.domain_id)")->capture_default_str();
  app.add_option("--dds-config", o.config, "Cyclone DDS XML (e.g. config/dds/cyclonedds-loopback.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--timeout-s", o.timeout_s, "Give up after this many seconds (echo/status: 0 = forever)")
      ->capture_default_str();
  app.require_subcommand(1);

  auto* topics = app.add_subcommand("topics", "List the topics other participants publish, with their rates");
  double measure_s = 2.0;
  bool topics_json = false;
  topics->add_option("--measure-s", measure_s, "Count samples this long per known topic (0 = list only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  topics->add_flag("--json", topics_json, "Print a JSON array instead of the table");
  std::string echo_topic;
  auto* echo = app.add_subcommand("echo", "Print the samples of one topic as JSON lines");
  echo->add_option("topic", echo_topic, "ROS topic name, e.g. /points")->required();
  echo->add_option("--count", o.count, "Stop after this many samples");
  bool once = false;
  auto* status = app.add_subcommand("status", "Live view of /cairn/status");
  status->add_flag("--once", once, "Print one status and exit");
  CommandArgs ca;
  auto* command = app.add_subcommand("command", "Send a command and wait for the acknowledgement");
  command->add_option("kind", ca.kind, "set-mode | pause | resume | goto | segment-priority | coverage")->required();
  command->add_option("--mode", ca.mode, "set-mode: manual | explore | return_home | idle | hold");
  command->add_option("--waypoint", ca.waypoint, "goto: X Y [Z [YAW_DEG]] in --frame")->expected(2, 4);
  command->add_option("--frame", ca.frame, "goto: frame of the waypoint")->capture_default_str();
  command->add_option("--segment", ca.segment, "segment-priority / coverage: segment id");
  command->add_option("--priority", ca.priority, "segment-priority: higher first");
  command->add_option("--coverage-fraction", ca.coverage_fraction, "coverage: 0..1");
  command->add_option("--coverage-resolution-m", ca.coverage_resolution_m, "coverage: surface sampling");
  command->add_option("--coverage-max-range-m", ca.coverage_max_range_m, "coverage: max viewing range");
  command->add_option("--sender", ca.sender, "name logged by the robot")->capture_default_str();
  DriveArgs da;
  auto* drive = app.add_subcommand("drive", "Teleop: publish a velocity setpoint on /cmd_vel for a while, then zero");
  drive->add_option("--linear", da.linear_m_s, "forward speed, m/s")->capture_default_str();
  drive->add_option("--angular", da.angular_rad_s, "yaw rate, rad/s (counter-clockwise positive)")->capture_default_str();
  drive->add_option("--duration-s", da.duration_s, "how long")->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  drive->add_option("--rate-hz", da.rate_hz, "setpoints per second")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  std::filesystem::path map_dir;
  auto* save_map = app.add_subcommand("save-map", "Write the latest /map/points to DIR/map.ply");
  save_map->add_option("dir", map_dir, "Output folder")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    if (*topics) return run_topics(o, measure_s, topics_json);
    if (*echo) return run_echo(o, echo_topic);
    if (*status) return run_status(o, once);
    if (*command) return run_command(o, ca);
    if (*save_map) return run_save_map(o, map_dir);
    if (*drive) return run_drive(o, da);
  } catch (const std::exception& e) {
    std::cerr << "cairn-station: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
