#pragma once
// Test helpers for the Velodyne tests: reading the nebula ground-truth rosbag2 (through the sqlite3
// command-line tool; the tests skip when it is absent), PCD reference clouds, and whole files.

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace cairn::drivers::test_support {

inline bool have_sqlite3_cli() { return std::system("sqlite3 -version > /dev/null 2>&1") == 0; }

struct BagPacket {
  std::int64_t message_time_ns = 0;
  std::vector<std::byte> bytes;  // 1206
};

inline int hex_nibble(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return c - 'a' + 10;
}

inline std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t o) {
  if (o + 4 > b.size()) return 0;
  return static_cast<std::uint32_t>(b[o]) | (static_cast<std::uint32_t>(b[o + 1]) << 8) |
         (static_cast<std::uint32_t>(b[o + 2]) << 16) | (static_cast<std::uint32_t>(b[o + 3]) << 24);
}

// velodyne_msgs/VelodyneScan CDR messages (layout in the folder's SOURCE.md) → raw packets in order.
inline std::vector<BagPacket> read_velodyne_scan_bag(const std::string& db3) {
  std::vector<BagPacket> out;
  const std::string cmd = "sqlite3 -readonly '" + db3 + "' \"select timestamp, hex(data) from messages order by timestamp\"";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return out;
  std::string line;
  char buf[65536];
  std::vector<std::string> lines;
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    line += buf;
    if (!line.empty() && line.back() == '\n') {
      line.pop_back();
      lines.push_back(line);
      line.clear();
    }
  }
  pclose(pipe);
  for (const std::string& l : lines) {
    const std::size_t bar = l.find('|');
    if (bar == std::string::npos) continue;
    const std::int64_t ts = std::stoll(l.substr(0, bar));
    std::vector<std::uint8_t> data;
    for (std::size_t i = bar + 1; i + 1 < l.size(); i += 2) {
      data.push_back(static_cast<std::uint8_t>(hex_nibble(l[i]) * 16 + hex_nibble(l[i + 1])));
    }
    std::size_t o = 4 + 8;  // encapsulation + header.stamp
    const std::uint32_t frame_len = le32(data, o);
    o += 4 + frame_len;
    o = (o + 3) & ~std::size_t{3};
    const std::uint32_t n = le32(data, o);
    o += 4;
    for (std::uint32_t i = 0; i < n && o + 8 + 1206 <= data.size(); ++i) {
      o += 8;  // stamp
      BagPacket p;
      p.message_time_ns = ts;
      p.bytes.resize(1206);
      std::memcpy(p.bytes.data(), data.data() + o, 1206);
      out.push_back(std::move(p));
      o += 1206 + 2;
    }
  }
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
