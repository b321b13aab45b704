// A Fast DDS 2.9 participant standing in for a ROS 2 ground station on rmw_fastrtps (dds.md §2-3), built
// from cairn's IDL by fastddsgen. Test helper for dds_interop_test; never linked into cairnd.
//   fastdds_peer listen --seconds S --out FILE [--cameras NAME[,NAME...]] [--odometry 1]
//       subscribes rt/points, rt/map/points, rt/map, rt/tf_static, rt/cairn/status (and rt/camera/NAME/compressed
//       per camera; with --odometry rt/odom, rt/tf, rt/odom/lidar and rt/path) with the QoS the ROS tools
//       use and writes one JSON line per sample with the keys of cairnd's --dds-log
//   fastdds_peer command --kind K [--mode M] --id N --out FILE [--seconds S]
//       publishes one cairn_msgs/Command on rt/cairn/command and writes the matching CommandAck
//   fastdds_peer latency-subscriber
//       the subscriber of tools/bench/dds-latency (same stdin/stdout protocol as its own Cyclone one):
//       takes rt/points, rt/odom and rt/map/points in listeners, prints "ready", and on a line
//       "window T0 T1" prints per topic "<topic> <received> <duplicates> <p50_us> <p99_us> <max_us>" for
//       the samples stamped (CLOCK_MONOTONIC ns in header.stamp) in [T0, T1)
// Exit code 0 on success, 3 when nothing (or no ack) arrived, 1 on usage/start-up errors.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <nlohmann/json.hpp>

#include "cairn/core/crc32.h"
#include "cairn_msgs/msg/CommandAckPubSubTypes.h"
#include "cairn_msgs/msg/CommandPubSubTypes.h"
#include "cairn_msgs/msg/StatusPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

using namespace eprosima::fastdds::dds;  // NOLINT(google-build-using-namespace): test helper

namespace {

using Clock = std::chrono::steady_clock;

DomainParticipant* make_participant() {
  DomainParticipantQos q = PARTICIPANT_QOS_DEFAULT;
  const std::string enclave = "enclave=/;";
  q.user_data().data_vec() = std::vector<eprosima::fastrtps::rtps::octet>(enclave.begin(), enclave.end());
  q.name("fastdds_peer");
  // UDP only with 4 MiB socket buffers: Fast DDS's defaults lose most fragments of ~0.7 MB sweeps
  // (dds.md §4, "fast-udp"); a ROS 2 station receiving clouds needs the same tuning.
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->receiveBufferSize = 4 * 1024 * 1024;
  udp->sendBufferSize = 4 * 1024 * 1024;
  q.transport().use_builtin_transports = false;
  q.transport().user_transports.push_back(udp);
  DomainParticipant* p = DomainParticipantFactory::get_instance()->create_participant(0, q);
  if (p == nullptr) throw std::runtime_error("cannot create the Fast DDS participant");
  return p;
}

DataReaderQos reader_qos(bool reliable, bool transient_local, std::int32_t depth) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = transient_local ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  return q;
}

std::uint32_t crc_of(const std::vector<std::uint8_t>& v) {
  return cairn::crc32_ieee(std::as_bytes(std::span(v.data(), v.size())));
}

nlohmann::json cloud_json(const std::string& topic, const sensor_msgs::msg::dds_::PointCloud2_& m) {
  nlohmann::json fields = nlohmann::json::array();
  for (const auto& f : m.fields()) {
    fields.push_back({{"name", f.name()}, {"offset", f.offset()}, {"datatype", f.datatype()}, {"count", f.count()}});
  }
  return {{"topic", topic}, {"stamp_sec", m.header().stamp().sec()}, {"stamp_nanosec", m.header().stamp().nanosec()},
          {"frame_id", m.header().frame_id()}, {"height", m.height()}, {"width", m.width()},
          {"fields", std::move(fields)}, {"is_bigendian", m.is_bigendian()}, {"point_step", m.point_step()},
          {"row_step", m.row_step()}, {"data_bytes", m.data().size()}, {"data_crc32", crc_of(m.data())},
          {"is_dense", m.is_dense()}};
}

nlohmann::json image_json(const std::string& topic, const sensor_msgs::msg::dds_::CompressedImage_& m) {
  return {{"topic", topic}, {"stamp_sec", m.header().stamp().sec()}, {"stamp_nanosec", m.header().stamp().nanosec()},
          {"frame_id", m.header().frame_id()}, {"format", m.format()}, {"data_bytes", m.data().size()},
          {"data_crc32", crc_of(m.data())}};
}

nlohmann::json tf_json(const tf2_msgs::msg::dds_::TFMessage_& m, const std::string& topic = "rt/tf_static") {
  nlohmann::json transforms = nlohmann::json::array();
  for (const auto& t : m.transforms()) {
    const auto& tr = t.transform().translation();
    const auto& q = t.transform().rotation();
    transforms.push_back({{"parent", t.header().frame_id()}, {"child", t.child_frame_id()},
                          {"translation", {tr.x(), tr.y(), tr.z()}}, {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}});
  }
  nlohmann::json j{{"topic", topic}, {"transforms", std::move(transforms)}};
  if (!m.transforms().empty()) {
    j["stamp_sec"] = m.transforms().front().header().stamp().sec();
    j["stamp_nanosec"] = m.transforms().front().header().stamp().nanosec();
  }
  return j;
}

nlohmann::json odometry_json(const std::string& topic, const nav_msgs::msg::dds_::Odometry_& m) {
  const auto& p = m.pose().pose().position();
  const auto& q = m.pose().pose().orientation();
  const auto& v = m.twist().twist().linear();
  const auto& w = m.twist().twist().angular();
  return {{"topic", topic},
          {"stamp_sec", m.header().stamp().sec()},
          {"stamp_nanosec", m.header().stamp().nanosec()},
          {"frame_id", m.header().frame_id()},
          {"child_frame_id", m.child_frame_id()},
          {"position", {p.x(), p.y(), p.z()}},
          {"orientation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"linear", {v.x(), v.y(), v.z()}},
          {"angular", {w.x(), w.y(), w.z()}}};
}

nlohmann::json grid_json(const nav_msgs::msg::dds_::OccupancyGrid_& m) {
  const auto& o = m.info().origin();
  return {{"topic", "rt/map"},
          {"stamp_sec", m.header().stamp().sec()},
          {"stamp_nanosec", m.header().stamp().nanosec()},
          {"frame_id", m.header().frame_id()},
          {"resolution", m.info().resolution()},
          {"width", m.info().width()},
          {"height", m.info().height()},
          {"origin", {o.position().x(), o.position().y()}},
          {"origin_orientation_xyzw", {o.orientation().x(), o.orientation().y(), o.orientation().z(), o.orientation().w()}},
          {"data_bytes", m.data().size()},
          {"data_crc32", crc_of(m.data())}};
}

nlohmann::json path_json(const nav_msgs::msg::dds_::Path_& m) {
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& s : m.poses()) {
    const auto& p = s.pose().position();
    const auto& q = s.pose().orientation();
    poses.push_back({{"stamp_sec", s.header().stamp().sec()}, {"stamp_nanosec", s.header().stamp().nanosec()},
                     {"frame_id", s.header().frame_id()}, {"position", {p.x(), p.y(), p.z()}},
                     {"orientation_xyzw", {q.x(), q.y(), q.z(), q.w()}}});
  }
  return {{"topic", "rt/path"}, {"frame_id", m.header().frame_id()}, {"poses", std::move(poses)}};
}

nlohmann::json status_json(const cairn_msgs::msg::dds_::Status_& m) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& s : m.sources()) names.push_back(s.name());
  return {{"topic", "rt/cairn/status"}, {"profile", m.profile()}, {"state", m.state()}, {"mode", m.mode()},
          {"paused", m.paused()}, {"sources", std::move(names)}, {"queues", m.queues().size()},
          {"stages", m.stages().size()}};
}

nlohmann::json ack_json(const cairn_msgs::msg::dds_::CommandAck_& m) {
  return {{"topic", "rt/cairn/command_ack"}, {"command_id", m.command_id()}, {"kind", m.kind()},
          {"result", m.result()}, {"reason", m.reason()}, {"mode", m.mode()}, {"paused", m.paused()}};
}

template <typename Message, typename ToJson>
int drain(DataReader* reader, std::ofstream& out, ToJson&& to_json) {
  int n = 0;
  Message m;
  SampleInfo info;
  while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    out << to_json(m).dump() << std::endl;
    ++n;
  }
  return n;
}

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> names;
  std::size_t start = 0;
  while (start < list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) names.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return names;
}

int listen(double seconds, const std::string& out_path, const std::vector<std::string>& cameras, bool odometry) {
  std::ofstream out(out_path);
  DomainParticipant* p = make_participant();
  TypeSupport cloud(new sensor_msgs::msg::dds_::PointCloud2_PubSubType());
  TypeSupport tf(new tf2_msgs::msg::dds_::TFMessage_PubSubType());
  TypeSupport status(new cairn_msgs::msg::dds_::Status_PubSubType());
  cloud.register_type(p);
  tf.register_type(p);
  status.register_type(p);
  TypeSupport image(new sensor_msgs::msg::dds_::CompressedImage_PubSubType());
  image.register_type(p);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  Topic* points_topic = p->create_topic("rt/points", cloud.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* map_topic = p->create_topic("rt/map/points", cloud.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* tf_topic = p->create_topic("rt/tf_static", tf.get_type_name(), TOPIC_QOS_DEFAULT);
  TypeSupport grid(new nav_msgs::msg::dds_::OccupancyGrid_PubSubType());
  grid.register_type(p);
  Topic* grid_topic = p->create_topic("rt/map", grid.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* status_topic = p->create_topic("rt/cairn/status", status.get_type_name(), TOPIC_QOS_DEFAULT);
  // As RViz2 / ros2 topic echo would: sensor_data for clouds, latched for map and tf_static.
  DataReader* points = sub->create_datareader(points_topic, reader_qos(false, false, 50));
  DataReader* map = sub->create_datareader(map_topic, reader_qos(true, true, 10));
  DataReader* tfr = sub->create_datareader(tf_topic, reader_qos(true, true, 100));
  DataReader* grid_reader = sub->create_datareader(grid_topic, reader_qos(true, true, 10));
  DataReader* st = sub->create_datareader(status_topic, reader_qos(true, false, 10));
  // Images as image_transport's compressed subscriber would: sensor_data QoS.
  std::vector<std::pair<std::string, DataReader*>> image_readers;
  for (const std::string& name : cameras) {
    const std::string topic = "rt/camera/" + name + "/compressed";
    Topic* t = p->create_topic(topic, image.get_type_name(), TOPIC_QOS_DEFAULT);
    image_readers.emplace_back(topic, sub->create_datareader(t, reader_qos(false, false, 50)));
  }
  // Odometry as RViz2 / tf2 would take it: reliable, deep queues (tf listeners buffer), latched path.
  TypeSupport odom(new nav_msgs::msg::dds_::Odometry_PubSubType());
  TypeSupport path(new nav_msgs::msg::dds_::Path_PubSubType());
  DataReader* odom_reader = nullptr;
  DataReader* tf_reader = nullptr;
  DataReader* lidar_odom_reader = nullptr;
  DataReader* path_reader = nullptr;
  if (odometry) {
    odom.register_type(p);
    path.register_type(p);
    odom_reader = sub->create_datareader(p->create_topic("rt/odom", odom.get_type_name(), TOPIC_QOS_DEFAULT),
                                         reader_qos(true, false, 5000));
    tf_reader = sub->create_datareader(p->create_topic("rt/tf", tf.get_type_name(), TOPIC_QOS_DEFAULT),
                                       reader_qos(true, false, 5000));
    lidar_odom_reader = sub->create_datareader(
        p->create_topic("rt/odom/lidar", odom.get_type_name(), TOPIC_QOS_DEFAULT), reader_qos(true, false, 100));
    path_reader = sub->create_datareader(p->create_topic("rt/path", path.get_type_name(), TOPIC_QOS_DEFAULT),
                                         reader_qos(true, true, 1));
  }
  int n = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (odometry) {
      n += drain<nav_msgs::msg::dds_::Odometry_>(odom_reader, out, [](const auto& m) { return odometry_json("rt/odom", m); });
      n += drain<tf2_msgs::msg::dds_::TFMessage_>(tf_reader, out, [](const auto& m) { return tf_json(m, "rt/tf"); });
      n += drain<nav_msgs::msg::dds_::Odometry_>(lidar_odom_reader, out,
                                                 [](const auto& m) { return odometry_json("rt/odom/lidar", m); });
      n += drain<nav_msgs::msg::dds_::Path_>(path_reader, out, path_json);
    }
    n += drain<sensor_msgs::msg::dds_::PointCloud2_>(points, out, [](const auto& m) { return cloud_json("rt/points", m); });
    n += drain<sensor_msgs::msg::dds_::PointCloud2_>(map, out, [](const auto& m) { return cloud_json("rt/map/points", m); });
    n += drain<tf2_msgs::msg::dds_::TFMessage_>(tfr, out, [](const auto& m) { return tf_json(m); });
    n += drain<nav_msgs::msg::dds_::OccupancyGrid_>(grid_reader, out, grid_json);
    n += drain<cairn_msgs::msg::dds_::Status_>(st, out, status_json);
    for (const auto& entry : image_readers) {
      const std::string& topic = entry.first;
      n += drain<sensor_msgs::msg::dds_::CompressedImage_>(entry.second, out,
                                                           [&topic](const auto& m) { return image_json(topic, m); });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return n > 0 ? 0 : 3;
}

int command(std::uint8_t kind, const std::string& mode, std::uint64_t id, double seconds, const std::string& out_path) {
  std::ofstream out(out_path, std::ios::app);
  DomainParticipant* p = make_participant();
  TypeSupport cmd(new cairn_msgs::msg::dds_::Command_PubSubType());
  TypeSupport ack(new cairn_msgs::msg::dds_::CommandAck_PubSubType());
  cmd.register_type(p);
  ack.register_type(p);
  Topic* cmd_topic = p->create_topic("rt/cairn/command", cmd.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* ack_topic = p->create_topic("rt/cairn/command_ack", ack.get_type_name(), TOPIC_QOS_DEFAULT);
  DataReader* acks = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT)->create_datareader(ack_topic, reader_qos(true, false, 10));
  DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = VOLATILE_DURABILITY_QOS;
  wq.history().kind = KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 10;
  DataWriter* writer = p->create_publisher(PUBLISHER_QOS_DEFAULT)->create_datawriter(cmd_topic, wq);
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  int rc = 3;
  while (Clock::now() < end) {
    PublicationMatchedStatus pm;
    SubscriptionMatchedStatus sm;
    writer->get_publication_matched_status(pm);
    acks->get_subscription_matched_status(sm);
    if (pm.current_count > 0 && sm.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  cairn_msgs::msg::dds_::Command_ c;
  c.header().frame_id("map");
  c.command_id(id);
  c.sender("fastdds_peer");
  c.kind(kind);
  c.mode(mode);
  c.waypoint().position().x(1.5);
  c.waypoint().orientation().w(1.0);
  c.coverage_fraction(0.5);
  // Like cairn-station, retransmit until acknowledged: matching is not symmetric, so cairnd's reader may
  // not know this writer yet when the first sample goes out. cairnd answers repeats without re-executing.
  auto next_write = Clock::now();
  while (rc == 3 && Clock::now() < end) {
    if (Clock::now() >= next_write) {
      if (!writer->write(&c)) {
        std::cerr << "fastdds_peer: write failed\n";
        return 1;
      }
      next_write = Clock::now() + std::chrono::milliseconds(500);
    }
    cairn_msgs::msg::dds_::CommandAck_ a;
    SampleInfo info;
    while (acks->take_next_sample(&a, &info) == ReturnCode_t::RETCODE_OK) {
      // Repeats of the ack (answers to retransmissions) are identical; the first one is the answer.
      if (!info.valid_data || a.command_id() != id || rc == 0) continue;
      out << ack_json(a).dump() << std::endl;
      rc = 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return rc;
}

// Records (header stamp, CLOCK_MONOTONIC at take) of every sample, taken on Fast DDS's receive thread
// the moment it is available, as a ROS 2 executor woken by the listener would.
template <typename Message>
class LatencyListener : public DataReaderListener {
 public:
  LatencyListener() { samples_.reserve(100000); }
  void on_data_available(DataReader* reader) override {
    SampleInfo info;
    while (reader->take_next_sample(&message_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      const std::int64_t at = static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
      const auto& stamp = message_.header().stamp();
      const std::lock_guard lock(mutex_);
      samples_.emplace_back(static_cast<std::int64_t>(stamp.sec()) * 1000000000 + stamp.nanosec(), at);
    }
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> samples() {
    const std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  Message message_;
  std::mutex mutex_;
  std::vector<std::pair<std::int64_t, std::int64_t>> samples_;
};

double nearest_rank(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

int latency_subscriber() {
  DomainParticipant* p = make_participant();
  TypeSupport cloud(new sensor_msgs::msg::dds_::PointCloud2_PubSubType());
  TypeSupport odom(new nav_msgs::msg::dds_::Odometry_PubSubType());
  cloud.register_type(p);
  odom.register_type(p);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  LatencyListener<sensor_msgs::msg::dds_::PointCloud2_> points_listener, map_listener;
  LatencyListener<nav_msgs::msg::dds_::Odometry_> odom_listener;
  // The QoS a ROS 2 subscriber asks for: sensor_data for clouds, rmw default (depth 10) for odometry,
  // latched for the map.
  sub->create_datareader(p->create_topic("rt/points", cloud.get_type_name(), TOPIC_QOS_DEFAULT),
                         reader_qos(false, false, 5), &points_listener);
  sub->create_datareader(p->create_topic("rt/odom", odom.get_type_name(), TOPIC_QOS_DEFAULT),
                         reader_qos(true, false, 10), &odom_listener);
  sub->create_datareader(p->create_topic("rt/map/points", cloud.get_type_name(), TOPIC_QOS_DEFAULT),
                         reader_qos(true, true, 1), &map_listener);
  std::printf("ready\n");
  std::fflush(stdout);
  std::int64_t w0 = 0, w1 = 0;
  char word[16] = {};
  const bool got = std::scanf("%15s %ld %ld", word, &w0, &w1) == 3;
  const std::pair<const char*, std::vector<std::pair<std::int64_t, std::int64_t>>> topics[] = {
      {"rt/points", points_listener.samples()}, {"rt/odom", odom_listener.samples()},
      {"rt/map/points", map_listener.samples()}};
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  if (!got) return 2;
  for (const auto& [topic, samples] : topics) {
    std::vector<double> latency_us;
    std::set<std::int64_t> stamps;
    std::size_t duplicates = 0;
    for (const auto& [stamp, at] : samples) {
      if (stamp < w0 || stamp >= w1) continue;
      if (!stamps.insert(stamp).second) {
        ++duplicates;
        continue;
      }
      latency_us.push_back(static_cast<double>(at - stamp) / 1e3);
    }
    const double max_us = latency_us.empty() ? NAN : *std::max_element(latency_us.begin(), latency_us.end());
    std::printf("%s %zu %zu %.1f %.1f %.1f\n", topic, latency_us.size(), duplicates, nearest_rank(latency_us, 0.5),
                nearest_rank(latency_us, 0.99), max_us);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "latency-subscriber") == 0) return latency_subscriber();
  std::map<std::string, std::string> a;
  if (argc < 2) {
    std::cerr << "usage: fastdds_peer listen|command [--key value]...\n";
    return 1;
  }
  for (int i = 2; i + 1 < argc; i += 2) a[argv[i]] = argv[i + 1];
  try {
    const double seconds = a.count("--seconds") ? std::stod(a["--seconds"]) : 10.0;
    if (std::strcmp(argv[1], "listen") == 0) {
      return listen(seconds, a.at("--out"), split_names(a.count("--cameras") ? a["--cameras"] : ""),
                    a.count("--odometry") && a["--odometry"] == "1");
    }
    if (std::strcmp(argv[1], "command") == 0) {
      return command(static_cast<std::uint8_t>(std::stoi(a.at("--kind"))), a.count("--mode") ? a["--mode"] : "",
                     std::stoull(a.at("--id")), seconds, a.at("--out"));
    }
  } catch (const std::exception& e) {
    std::cerr << "fastdds_peer: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "fastdds_peer: unknown mode " << argv[1] << "\n";
  return 1;
}
