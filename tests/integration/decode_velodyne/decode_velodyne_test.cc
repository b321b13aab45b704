// `cairn decode --sensor vlp16|hdl32e ... --csv` on real captures: one CSV row per return, counted
// independently from the raw packet bytes, the first row checked against a hand decode of the first
// firing (protocols.md §1.5–§1.8), the summary reporting the bytes as received; non-pcap input fails.
// `cairn import rosbag2` of the nebula VLP-16 and VLP-32C bags: one message per packet on the data
// stream, and a lockstep cairnd replay of the import decodes every packet without error.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <utility>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cairn/core/mcap_reader.h"
#include "cairn/drivers/pcap/pcap_reader.h"
#include "cairn/drivers/rosbag2/cdr_messages.h"
#include "cairn/drivers/rosbag2/rosbag2_reader.h"
#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools/cli/cairn";
const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kData = fs::path(CAIRN_SHARED_DATA_DIR);

std::uint32_t le16(const std::vector<std::uint8_t>& b, std::size_t o) { return b[o] | (b[o + 1] << 8U); }
std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t o) {
  return b[o] | (b[o + 1] << 8U) | (b[o + 2] << 16U) | (static_cast<std::uint32_t>(b[o + 3]) << 24U);
}

struct RawPacket {
  Time capture_time;
  std::vector<std::uint8_t> bytes;
};

std::vector<RawPacket> raw_data_packets(const fs::path& pcap) {
  std::vector<RawPacket> out;
  auto reader = drivers::PcapReader::open(pcap.string());
  EXPECT_TRUE(reader.ok());
  if (!reader) return out;
  EXPECT_TRUE((*reader)->for_each([&](const drivers::UdpDatagram& d) {
    if (d.dst_port != 2368) return;
    RawPacket p{d.capture_time, {}};
    for (std::byte b : d.payload) p.bytes.push_back(std::to_integer<std::uint8_t>(b));
    out.push_back(std::move(p));
  }).ok());
  return out;
}

// Firing slots with a non-zero distance: the number of points a single-return decode must give.
std::size_t nonzero_slots(const std::vector<RawPacket>& packets) {
  std::size_t n = 0;
  for (const RawPacket& p : packets) {
    for (std::size_t b = 0; b < 12; ++b) {
      for (std::size_t k = 0; k < 32; ++k) n += le16(p.bytes, 100 * b + 4 + 3 * k) != 0 ? 1 : 0;
    }
  }
  return n;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(std::move(cells));
  }
  return rows;
}

std::uint64_t summary_number(const std::string& text, const std::string& label) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(label + ": ([0-9]+)"))) return UINT64_MAX;
  return std::stoull(m[1].str());
}

TEST(DecodeVelodyneCli, Vlp16CaptureGivesOneRowPerReturnAndTheHandDecodedFirstPoint) {
  const fs::path pcap = kData / "velodyne-veloview-testdata/vlp-16-test-90deg-1-50-frames.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const fs::path dir = fresh_temp_dir("decode_vlp16");
  ASSERT_EQ(run_to_completion({kCairn.string(), "decode", "--sensor", "vlp16", pcap.string(), "--csv",
                               (dir / "points.csv").string()},
                              dir / "decode"),
            0)
      << read_file(dir / "decode.err");
  const std::string out = read_file(dir / "decode.out");
  const std::vector<RawPacket> packets = raw_data_packets(pcap);
  ASSERT_FALSE(packets.empty());
  EXPECT_EQ(packets[0].bytes[1204], 0x37);  // strongest: every non-zero slot is one point

  std::string header;
  const auto rows = read_csv(dir / "points.csv", header);
  EXPECT_EQ(header, "x,y,z,intensity,ring,azimuth_deg,distance_m,time_s");
  EXPECT_EQ(rows.size(), nonzero_slots(packets));
  EXPECT_EQ(summary_number(out, "points"), rows.size()) << out;
  EXPECT_EQ(summary_number(out, "data packets"), packets.size()) << out;
  EXPECT_NE(out.find("return mode byte 0x37 (strongest): " + std::to_string(packets.size()) + " packets"),
            std::string::npos)
      << out;
  // Early VLP-16 firmware reports the HDL-32E product byte; it is shown as received.
  EXPECT_NE(out.find("product id byte 0x21"), std::string::npos) << out;
  EXPECT_NE(out.find("rotations: "), std::string::npos);
  EXPECT_GE(summary_number(out, "rotations"), 45U) << out;  // 50 frames in the capture

  // First row = first non-zero slot of block 0 of the first packet.
  const std::vector<std::uint8_t>& p = packets[0].bytes;
  std::size_t k = 0;
  while (le16(p, 4 + 3 * k) == 0) ++k;
  ASSERT_LT(k, 16U) << "test expects a return in the first firing sequence";
  const int laser = static_cast<int>(k % 16);
  const double elevation_deg = laser % 2 == 0 ? -15.0 + laser : laser;  // §1.4: −15, +1, −13, +3, ...
  const int ring = static_cast<int>((elevation_deg + 15.0) / 2.0);
  const double r = le16(p, 4 + 3 * k) * 0.002;
  const double azimuth_deg = le16(p, 2) * 0.01 + 0.0;  // plus rotation during 2.304 µs · k
  const double az_next = le16(p, 102) * 0.01;
  const double az_deg = azimuth_deg + std::fmod(az_next - azimuth_deg + 360.0, 360.0) * (2.304 * laser) / 110.592;
  const double w = elevation_deg * M_PI / 180.0, a = az_deg * M_PI / 180.0;
  const double v = 0.04191 * std::tan(-w);
  const double xy = r * std::cos(w) - v * std::sin(w);
  ASSERT_EQ(rows[0].size(), 8U);
  EXPECT_NEAR(std::stod(rows[0][0]), xy * std::cos(a), 1e-4);   // x forward = Velodyne y
  EXPECT_NEAR(std::stod(rows[0][1]), -xy * std::sin(a), 1e-4);  // y left = −Velodyne x
  EXPECT_NEAR(std::stod(rows[0][2]), r * std::sin(w) + v * std::cos(w), 1e-4);
  EXPECT_EQ(std::stoi(rows[0][3]), p[6 + 3 * k]);
  EXPECT_EQ(std::stoi(rows[0][4]), ring);
  EXPECT_NEAR(std::stod(rows[0][5]), az_deg, 1e-3);
  EXPECT_NEAR(std::stod(rows[0][6]), r, 1e-6);
  // §1.8: µs past the hour placed in the capture clock's hour (±30 min), plus 2.304 µs per laser.
  const std::int64_t us = le32(p, 1200);
  const std::int64_t capture_s = packets[0].capture_time.ns() / 1'000'000'000;
  std::int64_t t_ns = (capture_s / 3600) * 3600 * 1'000'000'000LL + us * 1000;
  if (t_ns - packets[0].capture_time.ns() > 1800'000'000'000LL) t_ns -= 3600'000'000'000LL;
  if (t_ns - packets[0].capture_time.ns() < -1800'000'000'000LL) t_ns += 3600'000'000'000LL;
  t_ns += 2304 * laser;
  const std::string expected_time =
      std::to_string(t_ns / 1'000'000'000) + "." + [&] {
        std::string f = std::to_string(t_ns % 1'000'000'000);
        return std::string(9 - f.size(), '0') + f;
      }();
  EXPECT_EQ(rows[0][7], expected_time);
}

TEST(DecodeVelodyneCli, Hdl32eCaptureGivesOneRowPerReturn) {
  const fs::path pcap = kData / "velodyne-veloview-testdata/monterey-first-100-packets.pcap";
  if (!fs::exists(pcap)) GTEST_SKIP() << "missing " << pcap;
  const fs::path dir = fresh_temp_dir("decode_hdl32e");
  ASSERT_EQ(run_to_completion({kCairn.string(), "decode", "--sensor", "hdl32e", pcap.string(), "--csv",
                               (dir / "points.csv").string()},
                              dir / "decode"),
            0)
      << read_file(dir / "decode.err");
  const std::vector<RawPacket> packets = raw_data_packets(pcap);
  std::string header;
  const auto rows = read_csv(dir / "points.csv", header);
  EXPECT_EQ(rows.size(), nonzero_slots(packets));
  const std::string out = read_file(dir / "decode.out");
  EXPECT_NE(out.find("product id byte 0x21"), std::string::npos) << out;
  // Every ring of the 32-laser table appears.
  std::vector<int> per_ring(32, 0);
  for (const auto& row : rows) ++per_ring.at(static_cast<std::size_t>(std::stoi(row[4])));
  for (int n : per_ring) EXPECT_GT(n, 0);
}

TEST(DecodeVelodyneCli, NonPcapInputFailsWithTheReason) {
  const fs::path notpcap = kData / "nebula-decoder-ground-truth/velodyne/vlp16/1673400471837873222/metadata.yaml";
  if (!fs::exists(notpcap)) GTEST_SKIP() << "missing " << notpcap;
  const fs::path dir = fresh_temp_dir("decode_notpcap");
  EXPECT_EQ(run_to_completion({kCairn.string(), "decode", "--sensor", "vlp16", notpcap.string(), "--csv",
                               (dir / "points.csv").string()},
                              dir / "decode"),
            1);
  EXPECT_NE(read_file(dir / "decode.err").find("not a pcap or pcapng file"), std::string::npos)
      << read_file(dir / "decode.err");
}

struct BagCase {
  const char* bag;
  const char* profile;  // relative to the source dir
  const char* source;   // source name in the profile
  std::size_t min_packets, max_packets;  // SOURCE.md: messages × packets per message
};

void import_and_replay(const BagCase& c) {
  const fs::path bag = kData / c.bag;
  if (!fs::exists(bag)) GTEST_SKIP() << "missing " << bag;
  const fs::path profile = fs::path(CAIRN_SOURCE_DIR) / c.profile;
  const fs::path dir = fresh_temp_dir(std::string("import_") + c.source);

  // The bag's packets, counted from the CDR messages.
  auto reader = drivers::Rosbag2Reader::open(bag);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  std::vector<std::int64_t> stamps;
  ASSERT_TRUE((*reader)->for_each([&](const drivers::Rosbag2Message& m) {
    ASSERT_EQ(m.topic->type, "velodyne_msgs/msg/VelodyneScan");
    auto scan = drivers::parse_velodyne_scan_cdr(m.data);
    ASSERT_TRUE(scan.ok()) << scan.error().message;
    for (const auto& p : scan->packets) stamps.push_back(p.stamp.ns());
  }).ok());
  ASSERT_GE(stamps.size(), c.min_packets);
  ASSERT_LE(stamps.size(), c.max_packets);

  const fs::path mcap = dir / "import.mcap";
  ASSERT_EQ(run_to_completion({kCairn.string(), "import", "rosbag2", bag.string(), "--profile", profile.string(), "-o",
                               mcap.string()},
                              dir / "import"),
            0)
      << read_file(dir / "import.err");

  McapReader recording(mcap);
  std::uint16_t data_channel = 0;
  for (const McapChannel& ch : recording.channels()) {
    if (ch.topic == std::string("/") + c.source + "/data") data_channel = ch.id;
  }
  ASSERT_NE(data_channel, 0) << "no /" << c.source << "/data channel";
  std::vector<std::int64_t> log_times;
  std::size_t other = 0;
  const McapReadResult read = recording.read_messages([&](const McapMessageView& m) {
    if (m.channel_id == data_channel) {
      EXPECT_EQ(m.data.size(), 1206U);
      log_times.push_back(m.log_time.ns());
    } else {
      ++other;
    }
    return true;
  });
  EXPECT_TRUE(read.error.empty()) << read.error;
  EXPECT_EQ(other, 0U);
  EXPECT_EQ(log_times, stamps);  // one message per packet, log time = packet stamp, bag order

  const fs::path out = dir / "out";
  ASSERT_EQ(run_to_completion({kCairnd.string(), "--config", profile.string(), "--replay", mcap.string(), "--lockstep",
                               "--output-dir", out.string(), "--no-map"},
                              dir / "replay"),
            0)
      << read_file(dir / "replay.err");
  const nlohmann::json s = nlohmann::json::parse(read_file(out / "summary.json"));
  const nlohmann::json& lidar = s.at("lidar").at(std::string("decode.") + c.source);
  EXPECT_EQ(lidar.at("decode_errors").get<std::uint64_t>(), 0U) << lidar.dump();
  EXPECT_EQ(lidar.at("packets").get<std::size_t>(), stamps.size()) << lidar.dump();
  EXPECT_GE(lidar.at("sweeps").get<std::size_t>(), 3U) << lidar.dump();
}

TEST(ImportRosbag2, NebulaVlp16BagGivesOneMessagePerPacketAndReplaysWithoutErrors) {
  import_and_replay({"nebula-decoder-ground-truth/velodyne/vlp16/1673400471837873222",
                     "config/profiles/vlp16-static.yaml", "vlp16", 600, 604});
}

TEST(ImportRosbag2, NebulaVlp32cBagGivesOneMessagePerPacketAndReplaysWithoutErrors) {
  import_and_replay({"nebula-decoder-ground-truth/velodyne/vlp32/1713492677464078412",
                     "tests/integration/decode_velodyne/profiles/vlp32c-only.yaml", "vlp32c", 375, 380});
}

TEST(ImportRosbag2, OusterPacketTopicsGoToTheLidarAndImuStreams) {
  // A bag as ouster-ros records it: lidar and IMU PacketMsg topics (buf uint8[]), plus a topic of
  // another type that is skipped.
  const fs::path dir = fresh_temp_dir("import_ouster");
  const fs::path bag = dir / "bag";
  fs::create_directories(bag);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((bag / "bag_0.db3").c_str(), &db), SQLITE_OK);
  std::string sql =
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT "
      "NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB "
      "NOT NULL);"
      "INSERT INTO topics VALUES(1, '/ouster/lidar_packets', 'ouster_sensor_msgs/msg/PacketMsg', 'cdr', '');"
      "INSERT INTO topics VALUES(2, '/ouster/imu_packets', 'ouster_sensor_msgs/msg/PacketMsg', 'cdr', '');"
      "INSERT INTO topics VALUES(3, '/ouster/metadata', 'std_msgs/msg/String', 'cdr', '');";
  // 5 lidar packets of 24896 bytes (0x6140), 7 IMU packets of 48 bytes (0x30).
  for (int i = 0; i < 5; ++i) {
    sql += "INSERT INTO messages(topic_id, timestamp, data) VALUES(1, " + std::to_string(1000 + 10 * i) +
           ", X'0001000040610000' || zeroblob(24896));";
  }
  for (int i = 0; i < 7; ++i) {
    sql += "INSERT INTO messages(topic_id, timestamp, data) VALUES(2, " + std::to_string(1001 + 10 * i) +
           ", X'0001000030000000' || zeroblob(48));";
  }
  sql += "INSERT INTO messages(topic_id, timestamp, data) VALUES(3, 999, X'00010000050000006162636400');";
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);

  const fs::path profile = fs::path(CAIRN_SOURCE_DIR) / "config/profiles/ouster-os0-128.yaml";
  const fs::path mcap = dir / "import.mcap";
  ASSERT_EQ(run_to_completion({kCairn.string(), "import", "rosbag2", bag.string(), "--profile", profile.string(), "-o",
                               mcap.string()},
                              dir / "import"),
            0)
      << read_file(dir / "import.err") << read_file(dir / "import.out");
  McapReader recording(mcap);
  std::map<std::string, std::vector<std::pair<std::int64_t, std::size_t>>> by_topic;
  const McapReadResult read = recording.read_messages([&](const McapMessageView& m) {
    by_topic[recording.channel(m.channel_id)->topic].emplace_back(m.log_time.ns(), m.data.size());
    return true;
  });
  EXPECT_TRUE(read.error.empty()) << read.error;
  ASSERT_EQ(by_topic["/os0/data"].size(), 5U);
  ASSERT_EQ(by_topic["/os0_imu/imu"].size(), 7U);
  EXPECT_EQ(by_topic.size(), 2U);
  EXPECT_EQ(by_topic["/os0/data"][4], (std::pair<std::int64_t, std::size_t>{1040, 24896}));
  EXPECT_EQ(by_topic["/os0_imu/imu"][0], (std::pair<std::int64_t, std::size_t>{1001, 48}));
  EXPECT_NE(read_file(dir / "import.out").find("/ouster/metadata (std_msgs/msg/String): 1 messages skipped"),
            std::string::npos)
      << read_file(dir / "import.out");
}

TEST(ImportRosbag2, NonBagDirectoryFails) {
  const fs::path dir = fresh_temp_dir("import_nobag");
  EXPECT_EQ(run_to_completion({kCairn.string(), "import", "rosbag2", dir.string(), "--profile",
                               (fs::path(CAIRN_SOURCE_DIR) / "config/profiles/vlp16-static.yaml").string(), "-o",
                               (dir / "x.mcap").string()},
                              dir / "import"),
            1);
  EXPECT_NE(read_file(dir / "import.err").find("no .db3 file"), std::string::npos) << read_file(dir / "import.err");
}

}  // namespace
}  // namespace cairn::testing
