// rosbag2 (sqlite3 + CDR) reading without ROS: the nebula VLP-16 bag gives its VelodyneScan messages
// and packets in order; CDR parsing rejects truncated and inconsistent messages with the byte
// offset, reads big-endian CDR too, and parses ouster PacketMsg buffers; a synthetic Ouster bag
// written with SQLite is read back topic by topic.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cairn/drivers/rosbag2/cdr_messages.h"
#include "cairn/drivers/rosbag2/rosbag2_reader.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> bytes(std::initializer_list<int> v) {
  std::vector<std::byte> out;
  for (int b : v) out.push_back(static_cast<std::byte>(b));
  return out;
}

void put_u32(std::vector<std::byte>& out, std::uint32_t v, bool big_endian = false) {
  for (int i = 0; i < 4; ++i) {
    const int shift = big_endian ? 8 * (3 - i) : 8 * i;
    out.push_back(static_cast<std::byte>((v >> shift) & 0xFF));
  }
}

// A VelodyneScan with `n` packets whose data bytes are all `fill`.
std::vector<std::byte> velodyne_scan(std::uint32_t n, const std::string& frame, bool big_endian = false) {
  std::vector<std::byte> m = bytes({0, big_endian ? 0 : 1, 0, 0});
  put_u32(m, 1700000000, big_endian);
  put_u32(m, 5, big_endian);
  put_u32(m, static_cast<std::uint32_t>(frame.size() + 1), big_endian);
  for (char c : frame) m.push_back(static_cast<std::byte>(c));
  m.push_back(std::byte{0});
  while ((m.size() - 4) % 4 != 0) m.push_back(std::byte{0});
  put_u32(m, n, big_endian);
  for (std::uint32_t i = 0; i < n; ++i) {
    while ((m.size() - 4) % 4 != 0) m.push_back(std::byte{0});
    put_u32(m, 1700000000 + i, big_endian);
    put_u32(m, 999'999'999, big_endian);
    m.insert(m.end(), 1206, static_cast<std::byte>(i + 1));
  }
  return m;
}

TEST(Rosbag2Cdr, ParsesAVelodyneScanWithPaddingBetweenPackets) {
  const auto m = velodyne_scan(3, "velodyne");
  auto scan = parse_velodyne_scan_cdr(m);
  ASSERT_TRUE(scan.ok()) << scan.error().message;
  EXPECT_EQ(scan->frame_id, "velodyne");
  EXPECT_EQ(scan->stamp.ns(), 1'700'000'000'000'000'005LL);
  ASSERT_EQ(scan->packets.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(scan->packets[i].stamp.ns(), (1'700'000'000LL + static_cast<std::int64_t>(i)) * 1'000'000'000 + 999'999'999);
    ASSERT_EQ(scan->packets[i].data.size(), 1206U);
    EXPECT_EQ(scan->packets[i].data.front(), static_cast<std::byte>(i + 1));
    EXPECT_EQ(scan->packets[i].data.back(), static_cast<std::byte>(i + 1));
  }
}

TEST(Rosbag2Cdr, ReadsBigEndianCdr) {
  const auto m = velodyne_scan(2, "lidar", true);
  auto scan = parse_velodyne_scan_cdr(m);
  ASSERT_TRUE(scan.ok()) << scan.error().message;
  EXPECT_EQ(scan->packets.size(), 2U);
  EXPECT_EQ(scan->frame_id, "lidar");
}

TEST(Rosbag2Cdr, RejectsTruncatedAndInconsistentMessagesNamingTheOffset) {
  auto m = velodyne_scan(2, "velodyne");
  m.resize(m.size() - 1);
  auto cut = parse_velodyne_scan_cdr(m);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("'packets[].data' at byte offset 1256"), std::string::npos) << cut.error().message;

  auto huge = velodyne_scan(1, "velodyne");
  huge[28] = std::byte{0xFF};  // packet count 255 (offset 4 + 8 + 4 + 12 rounded)
  EXPECT_FALSE(parse_velodyne_scan_cdr(huge).ok());

  EXPECT_FALSE(parse_velodyne_scan_cdr(bytes({0, 1})).ok());
  auto bad_rep = velodyne_scan(1, "v");
  bad_rep[0] = std::byte{0x12};
  auto rep = parse_velodyne_scan_cdr(bad_rep);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().message.find("byte offset 0"), std::string::npos);

  auto long_string = bytes({0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  put_u32(long_string, 1000);
  auto s = parse_velodyne_scan_cdr(long_string);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("header.frame_id"), std::string::npos) << s.error().message;

  auto bad_ns = velodyne_scan(1, "v");
  bad_ns[8] = std::byte{0xFF};
  bad_ns[9] = std::byte{0xFF};
  bad_ns[10] = std::byte{0xFF};
  bad_ns[11] = std::byte{0xFF};
  EXPECT_FALSE(parse_velodyne_scan_cdr(bad_ns).ok());
}

TEST(Rosbag2Cdr, ParsesOusterPacketMsgBuffers) {
  auto m = bytes({0, 1, 0, 0});
  put_u32(m, 5);
  for (int i = 0; i < 5; ++i) m.push_back(static_cast<std::byte>(10 + i));
  auto buf = parse_ouster_packet_msg_cdr(m);
  ASSERT_TRUE(buf.ok()) << buf.error().message;
  ASSERT_EQ(buf->size(), 5U);
  EXPECT_EQ((*buf)[4], std::byte{14});
  m.pop_back();
  EXPECT_FALSE(parse_ouster_packet_msg_cdr(m).ok());
}

TEST(Rosbag2Reader, ReadsTheNebulaVlp16BagInTimestampOrder) {
  const fs::path bag = fs::path(CAIRN_SHARED_DATA_DIR) / "nebula-decoder-ground-truth/velodyne/vlp16/1673400471837873222";
  if (!fs::exists(bag)) GTEST_SKIP() << "missing " << bag;
  auto reader = Rosbag2Reader::open(bag);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  ASSERT_EQ((*reader)->topics().size(), 1U);
  const Rosbag2Topic& topic = (*reader)->topics()[0];
  EXPECT_EQ(topic.name, "/velodyne_packets");
  EXPECT_EQ(topic.type, "velodyne_msgs/msg/VelodyneScan");
  EXPECT_EQ(topic.serialization_format, "cdr");
  EXPECT_EQ(topic.message_count, 4U);
  std::vector<std::int64_t> times;
  std::size_t packets = 0;
  Time previous_stamp = Time::min();
  ASSERT_TRUE((*reader)->for_each([&](const Rosbag2Message& m) {
    times.push_back(m.log_time.ns());
    auto scan = parse_velodyne_scan_cdr(m.data);
    ASSERT_TRUE(scan.ok()) << scan.error().message;
    EXPECT_EQ(scan->frame_id, "velodyne");
    EXPECT_GE(scan->packets.size(), 150U);
    EXPECT_LE(scan->packets.size(), 151U);
    for (const auto& p : scan->packets) {
      EXPECT_EQ(std::to_integer<int>(p.data[0]), 0xFF);  // block flag FF EE
      EXPECT_EQ(std::to_integer<int>(p.data[1]), 0xEE);
      EXPECT_EQ(std::to_integer<int>(p.data[1204]), 0x39);  // dual
      EXPECT_EQ(std::to_integer<int>(p.data[1205]), 0x22);  // VLP-16
      EXPECT_GE(p.stamp, previous_stamp);
      previous_stamp = p.stamp;
    }
    packets += scan->packets.size();
  }).ok());
  ASSERT_EQ(times.size(), 4U);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  EXPECT_EQ(times.back(), 1673400472138016708LL);  // the reference PCD's message (SOURCE.md)
  EXPECT_GE(packets, 600U);
}

TEST(Rosbag2Reader, ReadsASyntheticOusterBagByTopic) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_rosbag2_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db3 = dir / "bag_0.db3";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db3.c_str(), &db), SQLITE_OK);
  const char* schema =
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format TEXT "
      "NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data BLOB "
      "NOT NULL);"
      "INSERT INTO topics VALUES(1, '/ouster/lidar_packets', 'ouster_sensor_msgs/msg/PacketMsg', 'cdr', '');"
      "INSERT INTO topics VALUES(2, '/ouster/imu_packets', 'ouster_sensor_msgs/msg/PacketMsg', 'cdr', '');"
      // Inserted out of order: the reader sorts by timestamp.
      "INSERT INTO messages VALUES(1, 1, 300, X'000100000300000001020300');"
      "INSERT INTO messages VALUES(2, 2, 100, X'00010000020000000A0B');"
      "INSERT INTO messages VALUES(3, 1, 200, X'0001000001000000FF');";
  ASSERT_EQ(sqlite3_exec(db, schema, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);

  auto reader = Rosbag2Reader::open(dir);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  ASSERT_EQ((*reader)->topics().size(), 2U);
  std::vector<std::int64_t> all;
  ASSERT_TRUE((*reader)->for_each([&](const Rosbag2Message& m) { all.push_back(m.log_time.ns()); }).ok());
  EXPECT_EQ(all, (std::vector<std::int64_t>{100, 200, 300}));
  std::vector<std::size_t> lidar_sizes;
  ASSERT_TRUE((*reader)->for_each(
      [&](const Rosbag2Message& m) {
        EXPECT_EQ(m.topic->name, "/ouster/lidar_packets");
        auto buf = parse_ouster_packet_msg_cdr(m.data);
        ASSERT_TRUE(buf.ok()) << buf.error().message;
        lidar_sizes.push_back(buf->size());
      },
      {"/ouster/lidar_packets"}).ok());
  EXPECT_EQ(lidar_sizes, (std::vector<std::size_t>{1, 3}));
  fs::remove_all(dir);
}

TEST(Rosbag2Reader, RejectsFoldersWithoutBagsAndNonSqliteFiles) {
  const fs::path dir = fs::temp_directory_path() / ("cairn_rosbag2_empty_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto none = Rosbag2Reader::open(dir);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no .db3 file"), std::string::npos);
  {
    std::FILE* f = std::fopen((dir / "junk.db3").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("this is not an sqlite database, just text that is long enough to look like a header", f);
    std::fclose(f);
  }
  EXPECT_FALSE(Rosbag2Reader::open(dir).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cairn::drivers
