#pragma once
// Test helpers for the Velodyne tests: reading the nebula ground-truth rosbag2 (through
// cairn::drivers::Rosbag2Reader), PCD reference clouds, and whole files.

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cairn/drivers/rosbag2/cdr_messages.h"
#include "cairn/drivers/rosbag2/rosbag2_reader.h"

namespace cairn::drivers::test_support {

// The bag is read with cairn's own rosbag2 reader (libsqlite3), so it no longer needs the sqlite3
// command-line tool; kept for the callers' skip checks.
inline bool have_sqlite3_cli() { return true; }

struct BagPacket {
  std::int64_t message_time_ns = 0;
  std::vector<std::byte> bytes;  // 1206
};

// velodyne_msgs/VelodyneScan CDR messages (layout in the folder's SOURCE.md) → raw packets in order.
// An unreadable bag or a malformed message ends the list early (the callers check the count).
inline std::vector<BagPacket> read_velodyne_scan_bag(const std::string& db3) {
  std::vector<BagPacket> out;
  auto reader = Rosbag2Reader::open(db3);
  if (!reader) return out;
  bool malformed = false;
  const Result<void> read = (*reader)->for_each([&](const Rosbag2Message& m) {
    if (malformed || m.topic->type != "velodyne_msgs/msg/VelodyneScan") return;
    auto scan = parse_velodyne_scan_cdr(m.data);
    if (!scan) {
      malformed = true;
      return;
    }
    for (const VelodyneScanPacket& p : scan->packets) {
      out.push_back({m.log_time.ns(), std::vector<std::byte>(p.data.begin(), p.data.end())});
    }
  });
  (void)read;
  return out;
}

// Binary PCD v0.7 reader: every field converted to double, by name.
struct PcdCloud {
  std::size_t points = 0;
  std::map<std::string, std::vector<double>> fields;
};

inline bool read_pcd(const std::string& path, PcdCloud& cloud) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<std::string> names;
  std::vector<int> sizes;
  std::vector<char> types;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "FIELDS") {
      for (std::string n; ss >> n;) names.push_back(n);
    } else if (key == "SIZE") {
      for (int s; ss >> s;) sizes.push_back(s);
    } else if (key == "TYPE") {
      for (char t; ss >> t;) types.push_back(t);
    } else if (key == "POINTS") {
      ss >> cloud.points;
    } else if (key == "DATA") {
      break;
    }
  }
  std::size_t record = 0;
  for (int s : sizes) record += static_cast<std::size_t>(s);
  std::vector<char> raw(record * cloud.points);
  in.read(raw.data(), static_cast<std::streamsize>(raw.size()));
  if (static_cast<std::size_t>(in.gcount()) != raw.size()) return false;
  for (std::size_t f = 0, off = 0; f < names.size(); off += static_cast<std::size_t>(sizes[f]), ++f) {
    std::vector<double>& col = cloud.fields[names[f]];
    col.resize(cloud.points);
    for (std::size_t i = 0; i < cloud.points; ++i) {
      const char* p = raw.data() + i * record + off;
      double v = 0;
      if (types[f] == 'F' && sizes[f] == 4) {
        float x;
        std::memcpy(&x, p, 4);
        v = x;
      } else if (types[f] == 'U') {
        std::uint64_t u = 0;
        std::memcpy(&u, p, static_cast<std::size_t>(sizes[f]));
        v = static_cast<double>(u);
      }
      col[i] = v;
    }
  }
  return true;
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace cairn::drivers::test_support
