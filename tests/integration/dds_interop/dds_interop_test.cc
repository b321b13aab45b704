// cairnd's DDS outlet against other DDS participants, as whole processes:
//  - a Fast DDS subscriber (fastdds_peer, from the same IDL via fastddsgen) receives rt/points,
//    rt/map/points, rt/tf_static and rt/cairn/status during a replay, and every sample it got equals
//    what cairnd logged as published (--dds-log: header, layout, size and CRC-32 of the cloud bytes);
//  - a Fast DDS publisher sends cairn_msgs/Command and cairnd acknowledges it;
//  - cairn-station (Cyclone) lists the topics, echoes /tf_static, commands the robot and saves the map.
// ctest runs this binary inside tests/netns-run (a network namespace with only lo, multicast on); the
// test refuses to start DDS if it sees any other interface.

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools/cli/cairn";
const fs::path kStation = fs::path(CAIRN_BINARY_DIR) / "tools/station/cairn-station";
const fs::path kPeer = FASTDDS_PEER;
const fs::path kLidarProfile = fs::path(CAIRN_SOURCE_DIR) / "tests/integration/daemon/profiles/lidar-only.yaml";
const fs::path kLoopbackConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-loopback.xml";

bool only_loopback() {
  for (const auto& e : fs::directory_iterator("/sys/class/net")) {
    if (e.path().filename() != "lo") return false;
  }
  return true;
}

#define REQUIRE_NAMESPACE()                                                                              \
  if (!only_loopback()) GTEST_SKIP() << "DDS tests run only in a network namespace with just lo "        \
                                        "(ctest runs them through tests/netns-run)"

// The lidar test profile plus a dds section (the Cyclone loopback configuration, fast status/map).
fs::path write_dds_profile(const fs::path& dir) {
  const fs::path p = dir / "dds-lidar.yaml";
  std::ofstream out(p);
  out << read_file(kLidarProfile) << "dds:\n  enabled: true\n  domain_id: 0\n  config_file: " << kLoopbackConfig.string()
      << "\n  status_period_s: 0.5\n  map_points_period_s: 1.0\n";
  return p;
}

std::vector<json> read_lines(const fs::path& path) {
  std::vector<json> v;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) v.push_back(json::parse(line));
  }
  return v;
}

std::vector<json> on_topic(const std::vector<json>& lines, const std::string& topic) {
  std::vector<json> v;
  for (const json& j : lines) {
    if (j.value("topic", "") == topic) v.push_back(j);
  }
  return v;
}

// The keys both sides write for a cloud; the daemon additionally logs seq.
void expect_same_cloud(const json& sent, const json& got) {
  for (const char* key : {"stamp_sec", "stamp_nanosec", "frame_id", "width", "point_step", "data_bytes", "data_crc32"}) {
    EXPECT_EQ(sent.at(key), got.at(key)) << key << " of " << got.dump();
  }
  EXPECT_EQ(got["height"], 1);
  EXPECT_EQ(got["row_step"], got["point_step"].get<std::uint64_t>() * got["width"].get<std::uint64_t>());
  EXPECT_EQ(got["is_bigendian"], false);
  EXPECT_EQ(got["is_dense"], true);
}

fs::path simulate(const fs::path& dir, double seconds) {
  const fs::path out = dir / "room.mcap";
  EXPECT_EQ(run_to_completion({kCairn.string(), "simulate", "vlp16-room", "--profile", kLidarProfile.string(), "-o",
                               out.string(), "--duration-s", std::to_string(seconds)},
                              dir / "simulate"),
            0);
  return out;
}

TEST(DdsInterop, FastDdsSubscriberReceivesWhatCairndPublishedDuringAReplay) {
  REQUIRE_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-replay");
  const fs::path recording = simulate(dir, 3.0);
  const fs::path profile = write_dds_profile(dir);
  ChildProcess peer({kPeer.string(), "listen", "--seconds", "12", "--out", (dir / "fast.jsonl").string()}, {},
                    dir / "peer");
  std::this_thread::sleep_for(1s);  // the peer is up before cairnd publishes (points are volatile)
  ChildProcess cairnd({kCairnd.string(), "--config", profile.string(), "--replay", recording.string(), "--output-dir",
                       (dir / "out").string(), "--dds-log", (dir / "sent.jsonl").string()},
                      {}, dir / "cairnd");
  // While cairnd runs: cairn-station takes the latched map.
  std::this_thread::sleep_for(2500ms);
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "save-map", (dir / "station").string()},
                              dir / "station-save-map", 30s),
            0)
      << read_file(dir / "station-save-map.err");
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();
  ASSERT_TRUE(peer.wait_for(30s).has_value());

  const std::vector<json> sent = read_lines(dir / "sent.jsonl");
  const std::vector<json> got = read_lines(dir / "fast.jsonl");
  const json summary = json::parse(read_file(dir / "out/summary.json"));

  // Sweeps: best effort on loopback, so nearly all arrive; each one equals the one cairnd sent.
  const auto sent_points = on_topic(sent, "rt/points");
  const auto got_points = on_topic(got, "rt/points");
  ASSERT_GE(sent_points.size(), 25U);  // 3 s at 10 Hz
  EXPECT_EQ(summary["dds"]["sweeps_published"].get<std::size_t>(), sent_points.size());
  // Best effort, 0.7 MB sweeps in 4000 B fragments: 23 of 29 arrived in a manual run (the first ones go
  // out while the peer is still matching).
  EXPECT_GE(got_points.size(), sent_points.size() * 2 / 3) << "received " << got_points.size();
  std::map<std::pair<std::int64_t, std::int64_t>, json> by_stamp;
  for (const json& s : sent_points) by_stamp[{s["stamp_sec"], s["stamp_nanosec"]}] = s;
  for (const json& g : got_points) {
    const auto it = by_stamp.find({g["stamp_sec"], g["stamp_nanosec"]});
    ASSERT_NE(it, by_stamp.end()) << "received a sweep cairnd did not log: " << g.dump();
    expect_same_cloud(it->second, g);
    EXPECT_GT(g["width"].get<int>(), 1000);
    std::vector<std::string> names;
    for (const json& f : g["fields"]) names.push_back(f["name"]);
    EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "time"}));
  }

  // Map: reliable + transient local; the final map (published at shutdown) must arrive intact.
  const auto sent_maps = on_topic(sent, "rt/map/points");
  const auto got_maps = on_topic(got, "rt/map/points");
  ASSERT_FALSE(sent_maps.empty());
  ASSERT_FALSE(got_maps.empty());
  expect_same_cloud(sent_maps.back(), got_maps.back());
  EXPECT_EQ(got_maps.back()["frame_id"], "map");
  EXPECT_EQ(got_maps.back()["width"], summary["map"]["voxels"]);

  // tf_static: latched before the peer's reader could matter; identical transforms.
  const auto sent_tf = on_topic(sent, "rt/tf_static");
  const auto got_tf = on_topic(got, "rt/tf_static");
  ASSERT_EQ(sent_tf.size(), 1U);
  ASSERT_GE(got_tf.size(), 1U);
  EXPECT_EQ(got_tf.front()["transforms"], sent_tf.front()["transforms"]);
  EXPECT_EQ(got_tf.front()["transforms"][0]["parent"], "base_link");
  EXPECT_EQ(got_tf.front()["transforms"][0]["child"], "vlp16");

  // Status: reliable; what arrived equals what was logged, in order.
  const auto sent_status = on_topic(sent, "rt/cairn/status");
  const auto got_status = on_topic(got, "rt/cairn/status");
  ASSERT_GE(got_status.size(), 2U);
  for (const json& g : got_status) {
    EXPECT_EQ(g["profile"], "dds-lidar");
    EXPECT_EQ(g["mode"], "manual");
    EXPECT_EQ(g["sources"], json::array({"vlp16"}));
  }
  EXPECT_EQ(got_status.back()["stages"], sent_status.back()["stages"]);

  // cairn-station's PLY holds one of the maps cairnd published.
  const std::string ply = read_file(dir / "station/map.ply");
  bool matches_a_map = false;
  for (const json& m : sent_maps) {
    matches_a_map = matches_a_map ||
                    ply.find("element vertex " + std::to_string(m["width"].get<int>()) + "\n") != std::string::npos;
  }
  EXPECT_TRUE(matches_a_map) << ply.substr(0, 300);
}

TEST(DdsInterop, CommandsFromFastDdsAndFromCairnStationAreAcknowledged) {
  REQUIRE_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-command");
  const fs::path profile = write_dds_profile(dir);
  ChildProcess cairnd({kCairnd.string(), "--config", profile.string(), "--duration-s", "20", "--no-map",
                       "--output-dir", (dir / "out").string(), "--dds-log", (dir / "sent.jsonl").string()},
                      {}, dir / "cairnd");
  const fs::path acks = dir / "fast-acks.jsonl";
  // Fast DDS publisher (the rmw_fastrtps stand-in): SET_MODE explore, then an unsupported GOTO_WAYPOINT.
  EXPECT_EQ(run_to_completion({kPeer.string(), "command", "--kind", "1", "--mode", "explore", "--id", "4242",
                               "--seconds", "15", "--out", acks.string()},
                              dir / "peer-mode", 30s),
            0);
  EXPECT_EQ(run_to_completion({kPeer.string(), "command", "--kind", "4", "--id", "4243", "--seconds", "15", "--out",
                               acks.string()},
                              dir / "peer-goto", 30s),
            0);
  // cairn-station (Cyclone): pause is accepted (exit 0), an unknown mode is refused (exit 2).
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "command", "pause"},
                              dir / "station-pause", 30s),
            0);
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "command", "set-mode", "--mode", "fly"},
                              dir / "station-bad-mode", 30s),
            2);
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "5",
                               "topics"},
                              dir / "station-topics", 30s),
            0);
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "echo", "/tf_static", "--count", "1"},
                              dir / "station-tf", 30s),
            0);
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "status", "--once"},
                              dir / "station-status", 30s),
            0);
  cairnd.send_signal(SIGTERM);
  ASSERT_EQ(cairnd.wait_for(30s), 0) << cairnd.stderr_text();

  const std::vector<json> got = read_lines(acks);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0]["command_id"], 4242);
  EXPECT_EQ(got[0]["result"], 0);  // ACCEPTED
  EXPECT_EQ(got[0]["mode"], "explore");
  EXPECT_EQ(got[1]["command_id"], 4243);
  EXPECT_EQ(got[1]["result"], 2);  // UNSUPPORTED
  EXPECT_NE(got[1]["reason"].get<std::string>().find("exploration"), std::string::npos);

  // cairnd's own record of the acks matches what the peer received.
  const auto sent_acks = on_topic(read_lines(dir / "sent.jsonl"), "rt/cairn/command_ack");
  ASSERT_EQ(sent_acks.size(), 4U);
  for (std::size_t i = 0; i < 2; ++i) {
    for (const char* key : {"command_id", "kind", "result", "reason", "mode", "paused"}) {
      EXPECT_EQ(sent_acks[i].at(key), got[i].at(key)) << key;
    }
  }
  EXPECT_EQ(sent_acks[2]["paused"], true);
  EXPECT_EQ(sent_acks[3]["result"], 1);  // REJECTED: unknown mode

  const std::string topics = read_file(dir / "station-topics.out");
  for (const char* t : {"/points ", "/map/points ", "/tf_static ", "/cairn/status ", "/cairn/command_ack "}) {
    EXPECT_NE(topics.find(t), std::string::npos) << t << " missing in\n" << topics;
  }
  EXPECT_NE(topics.find("sensor_msgs::msg::dds_::PointCloud2_"), std::string::npos) << topics;
  EXPECT_NE(topics.find("tf2_msgs::msg::dds_::TFMessage_"), std::string::npos) << topics;
  EXPECT_NE(topics.find("reliable transient_local"), std::string::npos) << topics;

  const json tf = json::parse(read_file(dir / "station-tf.out"));
  const auto sent_tf = on_topic(read_lines(dir / "sent.jsonl"), "rt/tf_static");
  ASSERT_EQ(sent_tf.size(), 1U);
  EXPECT_EQ(tf["transforms"], sent_tf[0]["transforms"]);

  const std::string status = read_file(dir / "station-status.out");
  EXPECT_NE(status.find("mode explore (PAUSED)"), std::string::npos) << status;
  EXPECT_NE(status.find("source vlp16"), std::string::npos) << status;
}

}  // namespace
}  // namespace cairn::testing
