// cairnd's DDS outlet against other DDS participants, as whole processes:
//  - a Fast DDS subscriber (fastdds_peer, from the same IDL via fastddsgen) receives rt/points,
//    rt/map/points, rt/tf_static and rt/cairn/status during a replay, and every sample it got equals
//    what cairnd logged as published (--dds-log: header, layout, size and CRC-32 of the cloud bytes);
//  - a Fast DDS subscriber receives rt/camera/<name>/compressed during the replay of a recording of
//    camera frame records (MJPG passed through, YUYV as PNG): the bytes equal what cairnd logged and, for
//    JPEG, what was recorded;
//  - a Fast DDS subscriber receives rt/odom, rt/tf, rt/odom/lidar and rt/path while cairnd runs its
//    odometry on a replayed simulator course, each sample equal to one cairnd logged;
//  - a Fast DDS publisher sends cairn_msgs/Command and cairnd acknowledges it;
//  - cairn-station (Cyclone) lists the topics, echoes /tf_static, commands the robot and saves the map.
// ctest runs this binary inside tests/netns-run (a network namespace with only lo, multicast on); the
// test refuses to start DDS if it sees any other interface.

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../../support/tiny_jpeg.h"
#include "cairn/core/crc32.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/drivers/camera/camera_frame_record.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "../../support/loopback_namespace.h"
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
  REQUIRE_LOOPBACK_NAMESPACE();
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

  // Occupancy grid: published with each map, reliable + latched; the last one arrives intact.
  const auto sent_grids = on_topic(sent, "rt/map");
  const auto got_grids = on_topic(got, "rt/map");
  ASSERT_EQ(sent_grids.size(), sent_maps.size());
  ASSERT_FALSE(got_grids.empty());
  const json& grid = got_grids.back();
  for (const char* key : {"stamp_sec", "stamp_nanosec", "resolution", "width", "height", "origin", "data_crc32"}) {
    EXPECT_EQ(grid.at(key), sent_grids.back().at(key)) << key;
  }
  EXPECT_EQ(grid["frame_id"], "map");
  EXPECT_EQ(grid["data_bytes"], grid["width"].get<std::uint64_t>() * grid["height"].get<std::uint64_t>());
  EXPECT_EQ(grid["origin_orientation_xyzw"], json::array({0.0, 0.0, 0.0, 1.0}));
  EXPECT_GT(sent_grids.back()["occupied"].get<int>(), 100);  // the room's walls and furniture
  EXPECT_GT(sent_grids.back()["free"].get<int>(), 100);      // its floor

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

  // ... and its top view is a grey PNG of the size it reported, with at most one occupied cell per point.
  const std::string png = read_file(dir / "station/map.png");
  ASSERT_GE(png.size(), 33U);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  const auto be32 = [&png](std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 3]));
  };
  EXPECT_EQ(png[24], 8);  // bit depth
  EXPECT_EQ(png[25], 0);  // greyscale
  const std::string saved = read_file(dir / "station-save-map.out");
  const std::string size = std::to_string(be32(16)) + "x" + std::to_string(be32(20)) + " px";
  EXPECT_NE(saved.find(size), std::string::npos) << saved;
  const std::size_t occupied_at = saved.find(" m/px, ");
  ASSERT_NE(occupied_at, std::string::npos) << saved;
  const long occupied = std::stol(saved.substr(occupied_at + 7));
  EXPECT_GT(occupied, 0) << saved;
  EXPECT_LE(static_cast<std::size_t>(occupied), static_cast<std::size_t>(be32(16)) * be32(20)) << saved;
  bool within_a_map = false;
  for (const json& m : sent_maps) within_a_map = within_a_map || occupied <= m["width"].get<long>();
  EXPECT_TRUE(within_a_map) << saved;

  // ... and the latched /map as a map_server pair: a PNG the size of one of the grids cairnd sent.
  const std::string grid_png = read_file(dir / "station/occupancy.png");
  ASSERT_GE(grid_png.size(), 33U) << saved;
  EXPECT_EQ(grid_png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto grid_be32 = [&grid_png](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(grid_png[at + i]);
    return v;
  };
  bool grid_sent = false;
  for (const json& g : sent_grids) {
    grid_sent = grid_sent || (g["width"] == grid_be32(16) && g["height"] == grid_be32(20));
  }
  EXPECT_TRUE(grid_sent) << grid_be32(16) << "x" << grid_be32(20);
  const std::string grid_yaml = read_file(dir / "station/occupancy.yaml");
  EXPECT_NE(grid_yaml.find("image: occupancy.png\n"), std::string::npos) << grid_yaml;
  EXPECT_NE(grid_yaml.find("resolution: 0.05"), std::string::npos) << grid_yaml;
}

#ifdef CAIRN_SIM_BINARY
// The sim robot profile (VLP-16 on the spinning mount, Xsens, tracks, radar) with the loopback DDS config.
fs::path write_sim_dds_profile(const fs::path& dir) {
  const fs::path p = dir / "sim-dds.yaml";
  std::ofstream(p) << read_file(fs::path(CAIRN_SOURCE_DIR) / "config/profiles/sim.yaml")
                   << "dds:\n  enabled: true\n  domain_id: 0\n  config_file: " << kLoopbackConfig.string()
                   << "\n  status_period_s: 0.5\n  map_points_period_s: 2.0\n";
  return p;
}

bool same_transform(const json& sent, const json& got) {
  return sent.at("translation") == got.at("translation") && sent.at("rotation_xyzw") == got.at("rotation_xyzw");
}

TEST(DdsInterop, FastDdsSubscriberReceivesOdometryTfAndPathWhileCairndRunsItsOdometry) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-odometry");
  const fs::path recording = dir / "ramps.mcap";
  ASSERT_EQ(run_to_completion({CAIRN_SIM_BINARY, (fs::path(CAIRN_SOURCE_DIR) / "tools/sim/scenarios/ramps.yaml").string(),
                               "--seed", "2", "--duration", "5", "--record", recording.string(), "--ground-truth",
                               (dir / "gt.tum").string()},
                              dir / "sim"),
            0);
  const fs::path profile = write_sim_dds_profile(dir);
  ChildProcess peer({kPeer.string(), "listen", "--seconds", "14", "--odometry", "1", "--out",
                     (dir / "fast.jsonl").string()},
                    {}, dir / "peer");
  std::this_thread::sleep_for(1500ms);  // the peer has matched before the first sample (volatile topics)
  // At recorded speed: the outlet's latest-value hand-over then publishes (nearly) every IMU-rate sample.
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay", recording.string(),
                               "--no-map", "--output-dir", (dir / "out").string(), "--dds-log",
                               (dir / "sent.jsonl").string()},
                              dir / "cairnd", 60s),
            0)
      << read_file(dir / "cairnd.err");
  ASSERT_TRUE(peer.wait_for(30s).has_value());
  const std::vector<json> sent = read_lines(dir / "sent.jsonl");
  const std::vector<json> got = read_lines(dir / "fast.jsonl");
  const json summary = json::parse(read_file(dir / "out/summary.json"));
  ASSERT_TRUE(summary.contains("odometry")) << summary.dump(2);

  // Reliable topics: samples written before the peer's reader matched are not delivered (volatile), so
  // what arrived is everything sent from the first arrival on, none missing.
  const auto expect_no_loss_after_match = [](const std::vector<json>& sent_samples, const std::vector<json>& got_samples,
                                             const char* topic) {
    ASSERT_FALSE(got_samples.empty()) << topic;
    std::size_t first = 0;
    while (first < sent_samples.size() && (sent_samples[first]["stamp_sec"] != got_samples.front()["stamp_sec"] ||
                                           sent_samples[first]["stamp_nanosec"] != got_samples.front()["stamp_nanosec"])) {
      ++first;
    }
    EXPECT_LT(first, sent_samples.size() / 3) << topic << ": matched late";
    EXPECT_EQ(got_samples.size(), sent_samples.size() - first) << topic << ": lost samples after the match";
  };

  // rt/odom: what arrived is what was sent, field for field.
  const auto sent_odom = on_topic(sent, "rt/odom");
  const auto got_odom = on_topic(got, "rt/odom");
  ASSERT_GE(sent_odom.size(), 200U);  // 4+ s of 400 Hz IMU after initialisation, thinned by the hand-over
  EXPECT_EQ(summary["dds"]["odometry_published"].get<std::size_t>(), sent_odom.size());
  expect_no_loss_after_match(sent_odom, got_odom, "rt/odom");
  std::map<std::pair<std::int64_t, std::int64_t>, json> odom_by_stamp;
  for (const json& s : sent_odom) odom_by_stamp[{s["stamp_sec"], s["stamp_nanosec"]}] = s;
  for (const json& g : got_odom) {
    const auto it = odom_by_stamp.find({g["stamp_sec"], g["stamp_nanosec"]});
    ASSERT_NE(it, odom_by_stamp.end()) << "received odometry cairnd did not log: " << g.dump();
    for (const char* key : {"frame_id", "child_frame_id", "position", "orientation_xyzw", "linear", "angular"}) {
      EXPECT_EQ(it->second.at(key), g.at(key)) << key;
    }
  }
  EXPECT_EQ(got_odom.front()["frame_id"], "odom");
  EXPECT_EQ(got_odom.front()["child_frame_id"], "base_link");
  // The robot drives forward on the course: the odometry says so.
  EXPECT_GT(got_odom.back()["position"][0].get<double>(), 0.5);

  // rt/tf: map -> odom and odom -> base_link with every odometry sample.
  const auto sent_tf = on_topic(sent, "rt/tf");
  const auto got_tf = on_topic(got, "rt/tf");
  EXPECT_EQ(summary["dds"]["tf_published"].get<std::size_t>(), sent_tf.size());
  expect_no_loss_after_match(sent_tf, got_tf, "rt/tf");
  std::map<std::pair<std::int64_t, std::int64_t>, json> tf_by_stamp;
  for (const json& s : sent_tf) tf_by_stamp[{s["stamp_sec"], s["stamp_nanosec"]}] = s;
  bool corrected = false;
  for (const json& g : got_tf) {
    ASSERT_EQ(g["transforms"].size(), 2U) << g.dump();
    EXPECT_EQ(g["transforms"][0]["parent"], "map");
    EXPECT_EQ(g["transforms"][0]["child"], "odom");
    EXPECT_EQ(g["transforms"][1]["parent"], "odom");
    EXPECT_EQ(g["transforms"][1]["child"], "base_link");
    const auto it = tf_by_stamp.find({g["stamp_sec"], g["stamp_nanosec"]});
    ASSERT_NE(it, tf_by_stamp.end()) << "received a transform cairnd did not log: " << g.dump();
    EXPECT_TRUE(same_transform(it->second["map_odom"], g["transforms"][0])) << g.dump();
    EXPECT_TRUE(same_transform(it->second["odom_base"], g["transforms"][1])) << g.dump();
    corrected = corrected || g["transforms"][0]["translation"] != json::array({0.0, 0.0, 0.0});
  }
  EXPECT_TRUE(corrected) << "map -> odom never carried a lidar correction";

  // rt/odom/lidar: one per registered sweep, none lost.
  const auto sent_lidar = on_topic(sent, "rt/odom/lidar");
  const auto got_lidar = on_topic(got, "rt/odom/lidar");
  ASSERT_GE(sent_lidar.size(), 3U);
  EXPECT_EQ(summary["dds"]["lidar_odometry_published"].get<std::size_t>(), sent_lidar.size());
  ASSERT_EQ(got_lidar.size(), sent_lidar.size());
  for (std::size_t i = 0; i < got_lidar.size(); ++i) {
    EXPECT_EQ(got_lidar[i]["frame_id"], "map");
    EXPECT_EQ(got_lidar[i]["child_frame_id"], "base_link");
    for (const char* key : {"stamp_sec", "stamp_nanosec", "position", "orientation_xyzw"}) {
      EXPECT_EQ(got_lidar[i].at(key), sent_lidar[i].at(key)) << key << " of lidar pose " << i;
    }
  }

  // rt/path: latched; the last one holds every lidar pose, in order.
  const auto got_path = on_topic(got, "rt/path");
  ASSERT_FALSE(got_path.empty());
  const json& path = got_path.back();
  EXPECT_EQ(path["frame_id"], "map");
  ASSERT_EQ(path["poses"].size(), sent_lidar.size());
  for (std::size_t i = 0; i < sent_lidar.size(); ++i) {
    EXPECT_EQ(path["poses"][i]["position"], sent_lidar[i]["position"]) << "path pose " << i;
    EXPECT_EQ(path["poses"][i]["stamp_sec"], sent_lidar[i]["stamp_sec"]);
  }
}
#endif  // CAIRN_SIM_BINARY

// Two cameras: cam0 MJPG (tiny JPEGs, each with its own comment), cam1 YUYV.
fs::path write_camera_profile(const fs::path& dir, double camera_max_rate_hz = 0.0) {
  const fs::path p = dir / "dds-cameras.yaml";
  std::ofstream out(p);
  out << "description: \"integration tests: two cameras\"\nbase_frame: base_link\nsources:\n"
         "  - name: cam0\n    device: v4l2_camera\n"
         "    v4l2: {device_path: /dev/video0, width: 64, height: 48, frame_rate_hz: 10, pixel_format: MJPG}\n"
         "    expected_rate_hz: 10\n    critical: false\n    queue: {depth: 16, overflow: drop_oldest}\n"
         "  - name: cam1\n    device: v4l2_camera\n"
         "    v4l2: {device_path: /dev/video1, width: 32, height: 16, frame_rate_hz: 5, pixel_format: YUYV}\n"
         "    expected_rate_hz: 5\n    critical: false\n    queue: {depth: 16, overflow: drop_oldest}\n"
         "health:\n  period_s: 0.1\nrealtime:\n  enabled: false\n"
         "dds:\n  enabled: true\n  config_file: "
      << kLoopbackConfig.string() << "\n  status_period_s: 0.5\n  camera_max_rate_hz: " << camera_max_rate_hz << "\n";
  return p;
}

std::vector<std::byte> camera_record(std::uint32_t fourcc, std::uint32_t width, std::uint32_t height,
                                     std::uint32_t stride, std::uint32_t sequence, std::int64_t device_time_ns,
                                     const std::vector<std::uint8_t>& payload) {
  drivers::CameraFrameRecordHeader h;
  h.fourcc = fourcc;
  h.width = width;
  h.height = height;
  h.bytes_per_line = stride;
  h.sequence = sequence;
  h.flags = drivers::CameraFrameRecordFlags::kDeviceTimeMonotonic;
  h.device_time_ns = device_time_ns;
  std::vector<std::byte> record(drivers::kCameraFrameRecordHeaderBytes + payload.size());
  EXPECT_TRUE(drivers::encode_camera_frame_record(h, std::as_bytes(std::span(payload)), record).ok());
  return record;
}

struct RecordedJpeg {
  std::size_t bytes = 0;
  std::uint32_t crc = 0;
};

constexpr std::uint32_t kJpegFrames = 40;  // 4 s at 10 Hz
constexpr std::uint32_t kYuyvFrames = 20;  // 4 s at 5 Hz

// cam0: kJpegFrames tiny JPEGs (each with its own comment) at 10 Hz; cam1: kYuyvFrames YUYV frames at
// 5 Hz. Returns the JPEGs' size and CRC by camera sequence.
std::map<std::uint32_t, RecordedJpeg> write_camera_recording(const fs::path& profile_path, const fs::path& recording) {
  std::map<std::uint32_t, RecordedJpeg> recorded;
  const daemon::RobotProfile profile = daemon::load_robot_profile(profile_path);
  const daemon::RawStreamTable streams(profile);
  const std::uint16_t cam0 = streams.streams_of(0).at(0);
  const std::uint16_t cam1 = streams.streams_of(1).at(0);
  daemon::RawRecordingWriter writer(recording, profile, streams, true);
  const std::int64_t t0 = 1'700'000'000'000'000'000;  // log (receive) time
  const std::int64_t d0 = 5'000'000'000'000;           // device time, CLOCK_MONOTONIC
  for (std::uint32_t i = 0; i < kJpegFrames; ++i) {
    const std::vector<std::uint8_t> jpeg = testing::tiny_jpeg(64, 48, "cairn test frame " + std::to_string(i));
    recorded[i] = {jpeg.size(), crc32_ieee(std::as_bytes(std::span(jpeg)))};
    const std::int64_t dt = static_cast<std::int64_t>(i) * 100'000'000;
    EXPECT_TRUE(writer.write(cam0, Time::from_ns(t0 + dt + 3'000'000),
                             camera_record(drivers::kFourccMjpeg, 64, 48, 0, i, d0 + dt, jpeg)));
    if (i % 2 == 0) {
      std::vector<std::uint8_t> yuyv(32 * 2 * 16);
      for (std::size_t k = 0; k < yuyv.size(); ++k) yuyv[k] = static_cast<std::uint8_t>(16 + (k * 7 + i) % 220);
      EXPECT_TRUE(writer.write(cam1, Time::from_ns(t0 + dt + 5'000'000),
                               camera_record(drivers::kFourccYuyv, 32, 16, 64, i / 2, d0 + dt + 1'000'000, yuyv)));
    }
  }
  writer.close();
  return recorded;
}

TEST(DdsInterop, FastDdsSubscriberReceivesCameraImagesAsRecorded) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-camera");
  const fs::path profile_path = write_camera_profile(dir);
  const fs::path recording = dir / "cameras.mcap";
  std::map<std::uint32_t, RecordedJpeg> recorded = write_camera_recording(profile_path, recording);
  ASSERT_EQ(recorded.size(), kJpegFrames);

  ChildProcess peer({kPeer.string(), "listen", "--seconds", "12", "--cameras", "cam0,cam1", "--out",
                     (dir / "fast.jsonl").string()},
                    {}, dir / "peer");
  std::this_thread::sleep_for(1500ms);  // the peer is up before cairnd publishes (images are volatile)
  ChildProcess cairnd({kCairnd.string(), "--config", profile_path.string(), "--replay", recording.string(),
                       "--output-dir", (dir / "out").string(), "--dds-log", (dir / "sent.jsonl").string()},
                      {}, dir / "cairnd");
  // While cairnd replays: cairn-station echoes one JPEG frame.
  EXPECT_EQ(run_to_completion({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "10",
                               "echo", "/camera/cam0/compressed", "--count", "1"},
                              dir / "station-echo", 30s),
            0)
      << read_file(dir / "station-echo.err");
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();
  ASSERT_TRUE(peer.wait_for(30s).has_value());

  const std::vector<json> sent = read_lines(dir / "sent.jsonl");
  const std::vector<json> got = read_lines(dir / "fast.jsonl");
  const json summary = json::parse(read_file(dir / "out/summary.json"));

  // With the rate limit off the camera stage hands over every frame; the outlet publishes the newest
  // (a frame still unpublished when the next arrives is replaced: on this shared machine, rarely).
  // Every published JPEG is byte-identical to the recorded one.
  const auto sent_jpeg = on_topic(sent, "rt/camera/cam0/compressed");
  EXPECT_EQ(summary["camera"]["decode.cam0"]["published"], kJpegFrames);
  EXPECT_EQ(summary["camera"]["decode.cam0"]["errors"], 0);
  EXPECT_EQ(summary["camera"]["decode.cam1"]["published"], kYuyvFrames);
  ASSERT_GE(sent_jpeg.size(), kJpegFrames * 3 / 4) << read_file(dir / "sent.jsonl").substr(0, 2000);
  std::set<std::uint32_t> sequences;
  for (const json& s : sent_jpeg) {
    const std::uint32_t seq = s.at("camera_sequence");
    sequences.insert(seq);
    ASSERT_TRUE(recorded.count(seq)) << s.dump();
    EXPECT_EQ(s.at("format"), "jpeg");
    EXPECT_EQ(s.at("frame_id"), "cam0");
    EXPECT_EQ(s.at("data_bytes").get<std::size_t>(), recorded[seq].bytes);
    EXPECT_EQ(s.at("data_crc32").get<std::uint32_t>(), recorded[seq].crc);
    // Header stamp: the record's device time.
    EXPECT_EQ(s.at("stamp_sec").get<std::int64_t>() * 1'000'000'000 + s.at("stamp_nanosec").get<std::int64_t>(),
              5'000'000'000'000 + static_cast<std::int64_t>(seq) * 100'000'000);
  }
  EXPECT_EQ(sequences.size(), sent_jpeg.size());
  const auto sent_png = on_topic(sent, "rt/camera/cam1/compressed");
  ASSERT_GE(sent_png.size(), kYuyvFrames * 3 / 4);
  for (const json& s : sent_png) {
    EXPECT_EQ(s.at("format"), "png");
    EXPECT_EQ(s.at("frame_id"), "cam1");
    EXPECT_EQ(s.at("width"), 32);
    EXPECT_GT(s.at("data_bytes").get<std::size_t>(), 57U);  // signature + IHDR + IDAT + IEND chunks
  }
  EXPECT_EQ(summary["dds"]["camera_frames_published"], sent_jpeg.size() + sent_png.size());

  // The Fast DDS peer (best effort, sensor_data QoS): what arrived equals what cairnd sent.
  for (const char* topic : {"rt/camera/cam0/compressed", "rt/camera/cam1/compressed"}) {
    const auto sent_topic = on_topic(sent, topic);
    const auto got_topic = on_topic(got, topic);
    EXPECT_GE(got_topic.size(), sent_topic.size() * 2 / 3) << topic << ": received " << got_topic.size();
    std::map<std::pair<std::int64_t, std::int64_t>, json> by_stamp;
    for (const json& s : sent_topic) by_stamp[{s["stamp_sec"], s["stamp_nanosec"]}] = s;
    for (const json& g : got_topic) {
      const auto it = by_stamp.find({g["stamp_sec"], g["stamp_nanosec"]});
      ASSERT_NE(it, by_stamp.end()) << "received an image cairnd did not log: " << g.dump();
      for (const char* key : {"frame_id", "format", "data_bytes", "data_crc32"}) {
        EXPECT_EQ(it->second.at(key), g.at(key)) << key << " of " << g.dump();
      }
    }
  }

  // cairn-station decoded the same type.
  const json echoed = json::parse(read_file(dir / "station-echo.out"));
  EXPECT_EQ(echoed["topic"], "rt/camera/cam0/compressed");
  EXPECT_EQ(echoed["format"], "jpeg");
  bool echoed_a_sent_frame = false;
  for (const json& s : sent_jpeg) {
    echoed_a_sent_frame = echoed_a_sent_frame ||
                          (s["data_crc32"] == echoed["data_crc32"] && s["data_bytes"] == echoed["data_bytes"]);
  }
  EXPECT_TRUE(echoed_a_sent_frame) << echoed.dump();
}

// camera_max_rate_hz: the outlet takes at most that many frames a second per camera; the camera stage
// skips the others before converting them.
TEST(DdsInterop, CameraRateLimitThinsFramesBeforeConversion) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-camera-rate");
  const fs::path profile_path = write_camera_profile(dir, 2.0);
  const fs::path recording = dir / "cameras.mcap";
  const std::map<std::uint32_t, RecordedJpeg> recorded = write_camera_recording(profile_path, recording);
  ChildProcess cairnd({kCairnd.string(), "--config", profile_path.string(), "--replay", recording.string(),
                       "--output-dir", (dir / "out").string(), "--dds-log", (dir / "sent.jsonl").string()},
                      {}, dir / "cairnd");
  ASSERT_EQ(cairnd.wait_for(60s), 0) << cairnd.stderr_text();
  const std::vector<json> sent = read_lines(dir / "sent.jsonl");
  const json summary = json::parse(read_file(dir / "out/summary.json"));
  // 4 s of frames at 2 Hz: 8 or 9 taken (fewer if the replay stalls and catches up; never more than
  // the limit allows, whatever the machine's load).
  const auto sent_jpeg = on_topic(sent, "rt/camera/cam0/compressed");
  EXPECT_GE(sent_jpeg.size(), 4U);
  EXPECT_LE(sent_jpeg.size(), 10U);
  const json& cam0 = summary["camera"]["decode.cam0"];
  EXPECT_EQ(cam0["records"], kJpegFrames);
  EXPECT_EQ(cam0["published"].get<std::size_t>() + cam0["skipped"].get<std::size_t>(), kJpegFrames);
  EXPECT_EQ(cam0["published"].get<std::size_t>(), sent_jpeg.size());
  for (std::size_t i = 1; i < sent_jpeg.size(); ++i) {
    EXPECT_GT(sent_jpeg[i]["camera_sequence"].get<std::uint32_t>(),
              sent_jpeg[i - 1]["camera_sequence"].get<std::uint32_t>());
  }
  for (const json& s : sent_jpeg) {
    EXPECT_EQ(s.at("data_crc32").get<std::uint32_t>(), recorded.at(s.at("camera_sequence")).crc);
  }
  EXPECT_LE(on_topic(sent, "rt/camera/cam1/compressed").size(), 10U);
}

// IMU samples decoded by cairnd (here an Ouster IMU stream imported from a real capture) go out on /imu in
// the source's frame; cairn-station receives samples equal to ones cairnd logged as published.
TEST(DdsInterop, OusterImuSamplesArePublishedOnImu) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path pcap = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps/imu_zm_no_lidar.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const fs::path dir = fresh_temp_dir("dds-imu");
  const fs::path profile = dir / "ouster-imu.yaml";
  std::ofstream(profile) << "description: \"Ouster IMU stream over DDS (integration test)\"\n"
                         << "sources:\n  - name: os0_imu\n    device: ouster\n    udp:\n      streams:\n"
                         << "        - {name: imu, port: 7513}\n    expected_rate_hz: 100\n"
                         << "realtime: {enabled: false}\n"
                         << "dds:\n  enabled: true\n  domain_id: 0\n  config_file: " << kLoopbackConfig.string()
                         << "\n  status_period_s: 0.5\n";
  ASSERT_EQ(run_to_completion({kCairn.string(), "import", "pcap", pcap.string(), "--profile", profile.string(), "-o",
                               (dir / "imu.mcap").string()},
                              dir / "import"),
            0)
      << read_file(dir / "import.err");
  ChildProcess station({kStation.string(), "--dds-config", kLoopbackConfig.string(), "--timeout-s", "30", "echo",
                        "/imu", "--count", "3"},
                       {}, dir / "station");
  std::this_thread::sleep_for(1500ms);  // the station is up before cairnd publishes (best effort)
  // Slowed down so the outlet's latest-value hand-over publishes most samples and the station matches first.
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay", (dir / "imu.mcap").string(),
                               "--rate", "0.2", "--no-map", "--output-dir", (dir / "out").string(), "--dds-log",
                               (dir / "sent.jsonl").string()},
                              dir / "cairnd", 90s),
            0)
      << read_file(dir / "cairnd.err");
  const auto station_status = station.wait_for(30s);
  ASSERT_TRUE(station_status.has_value());
  EXPECT_EQ(*station_status, 0) << station.stderr_text();

  const auto sent = on_topic(read_lines(dir / "sent.jsonl"), "rt/imu");
  ASSERT_FALSE(sent.empty());
  for (const json& s : sent) {
    EXPECT_EQ(s.at("frame_id"), "os0_imu");
    const std::vector<double> a = s.at("linear_acceleration");
    EXPECT_NEAR(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 9.81, 0.5) << s.dump();  // a static sensor
  }
  std::size_t echoed = 0;
  std::istringstream lines(read_file(dir / "station.out"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    const json g = json::parse(line);
    ++echoed;
    bool was_sent = false;
    for (const json& s : sent) {
      was_sent = was_sent || (s["stamp_sec"] == g["stamp_sec"] && s["stamp_nanosec"] == g["stamp_nanosec"] &&
                              s["linear_acceleration"] == g["linear_acceleration"] &&
                              s["angular_velocity"] == g["angular_velocity"] && s["frame_id"] == g["frame_id"]);
    }
    EXPECT_TRUE(was_sent) << "received an IMU sample cairnd did not log: " << g.dump();
  }
  EXPECT_EQ(echoed, 3U);
}

TEST(DdsInterop, CommandsFromFastDdsAndFromCairnStationAreAcknowledged) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-command");
  const fs::path profile = write_dds_profile(dir);
  ChildProcess cairnd({kCairnd.string(), "--config", profile.string(), "--duration-s", "45", "--no-map",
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
  // A retransmitted command (same sender and id, here with another mode) gets the first ack, not a re-run.
  EXPECT_EQ(run_to_completion({kPeer.string(), "command", "--kind", "1", "--mode", "hold", "--id", "4242",
                               "--seconds", "15", "--out", acks.string()},
                              dir / "peer-mode-again", 30s),
            0);
  cairnd.send_signal(SIGTERM);
  ASSERT_EQ(cairnd.wait_for(30s), 0) << cairnd.stderr_text();

  const std::vector<json> got = read_lines(acks);
  ASSERT_EQ(got.size(), 3U);
  EXPECT_EQ(got[2]["command_id"], 4242);
  EXPECT_EQ(got[2]["mode"], "explore");
  EXPECT_EQ(got[2]["paused"], false);
  EXPECT_EQ(got[0]["command_id"], 4242);
  EXPECT_EQ(got[0]["result"], 0);  // ACCEPTED
  EXPECT_EQ(got[0]["mode"], "explore");
  EXPECT_EQ(got[1]["command_id"], 4243);
  EXPECT_EQ(got[1]["result"], 2);  // UNSUPPORTED
  EXPECT_NE(got[1]["reason"].get<std::string>().find("exploration"), std::string::npos);

  // cairnd's own record of the acks matches what the peer received.
  // Retransmissions are answered with the first ack and flagged as repeats; each command ran once.
  std::vector<json> sent_acks;
  for (const json& a : on_topic(read_lines(dir / "sent.jsonl"), "rt/cairn/command_ack")) {
    if (a.at("repeat") == true) {
      bool matches_first = false;
      for (const json& first : sent_acks) {
        matches_first = matches_first || (first.at("command_id") == a.at("command_id") &&
                                          first.at("result") == a.at("result") && first.at("mode") == a.at("mode"));
      }
      EXPECT_TRUE(matches_first) << a.dump();
    } else {
      sent_acks.push_back(a);
    }
  }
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
