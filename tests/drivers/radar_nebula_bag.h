#pragma once
// Test helpers for the Continental radar golden tests: the nebula ground-truth rosbag2 (sqlite3 CLI,
// CDR nebula_msgs/NebulaPackets) and the reference YAML dumps (top-level scalars plus a
// `detections:` list of flat maps), and the "equal after printing with 6 significant digits" check.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cairn::drivers::radar_test {

inline bool file_exists(const std::string& p) { return std::ifstream(p).good(); }
inline bool have_sqlite3_cli() { return std::system("sqlite3 -version > /dev/null 2>&1") == 0; }

inline std::vector<std::byte> from_hex(const std::string& hex) {
  std::vector<std::byte> out(hex.size() / 2);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::byte>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  return out;
}

inline std::uint32_t u32le(const std::vector<std::byte>& b, std::size_t off) {
  return static_cast<std::uint32_t>(b.at(off)) | (static_cast<std::uint32_t>(b.at(off + 1)) << 8) |
         (static_cast<std::uint32_t>(b.at(off + 2)) << 16) | (static_cast<std::uint32_t>(b.at(off + 3)) << 24);
}

// nebula_msgs/NebulaPackets in CDR (little-endian): 4-byte encapsulation, header.stamp (8),
// frame_id (u32 length incl. NUL, chars), u32 packet count, per packet: align 4, stamp (8),
// u32 data length, data bytes.
inline std::vector<std::vector<std::byte>> nebula_packets(const std::vector<std::byte>& cdr) {
  std::vector<std::vector<std::byte>> out;
  std::size_t off = 4 + 8;
  const std::uint32_t frame_id_len = u32le(cdr, off);
  off += 4 + frame_id_len;
  auto align4 = [&] { off = (off - 4 + 3) / 4 * 4 + 4; };  // CDR alignment is relative to after the encapsulation
  align4();
  const std::uint32_t count = u32le(cdr, off);
  off += 4;
  for (std::uint32_t i = 0; i < count; ++i) {
    align4();
    off += 8;
    const std::uint32_t len = u32le(cdr, off);
    off += 4;
    out.emplace_back(cdr.begin() + static_cast<std::ptrdiff_t>(off), cdr.begin() + static_cast<std::ptrdiff_t>(off + len));
    off += len;
  }
  return out;
}

// Every NebulaPacket of every bag message, messages in timestamp order; `message_of` (if given)
// receives the message index of each packet.
inline std::vector<std::vector<std::byte>> read_bag_packets(const std::string& db3, std::vector<std::size_t>* message_of = nullptr) {
  const std::string cmd = "sqlite3 -readonly '" + db3 + "' \"select hex(data) from messages order by timestamp\"";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::vector<std::vector<std::byte>> packets;
  if (!pipe) return packets;
  std::string line;
  std::size_t message = 0;
  char buf[65536];
  while (std::fgets(buf, sizeof(buf), pipe.get()) != nullptr) {
    line += buf;
    if (line.back() != '\n') continue;
    line.pop_back();
    for (auto& p : nebula_packets(from_hex(line))) {
      packets.push_back(std::move(p));
      if (message_of != nullptr) message_of->push_back(message);
    }
    ++message;
    line.clear();
  }
  return packets;
}

// The reference YAML: top-level scalars and a `detections:` list of flat maps.
struct ReferenceList {
  std::map<std::string, std::string> top;
  std::vector<std::map<std::string, std::string>> detections;
};
inline ReferenceList read_reference(const std::string& path) {
  ReferenceList r;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> keys;
  bool in_detections = false;
  while (std::getline(in, line)) {
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    std::string body = line.substr(indent);
    const bool item = body.rfind("- ", 0) == 0;
    if (item) body = body.substr(2);
    const std::size_t colon = body.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = body.substr(0, colon);
    const std::string value = colon + 1 < body.size() ? body.substr(colon + 2) : "";
    if (indent == 0) {
      in_detections = key == "detections";
      keys.clear();
    }
    if (in_detections && indent > 0) {
      if (item) r.detections.emplace_back();
      r.detections.back()[key] = value;
      continue;
    }
    // Nested maps: "header.stamp.sec" (two spaces per level).
    keys.resize(indent / 2);
    keys.push_back(key);
    if (!value.empty()) {
      std::string full;
      for (const std::string& k : keys) full += (full.empty() ? "" : ".") + k;
      r.top[full] = value;
    }
  }
  return r;
}

// |a − ref| ≤ half a unit of the 6th significant digit of ref (YAML printed with %g).
inline ::testing::AssertionResult equals_printed(const char* what, double ours, const std::string& ref_text) {
  const double ref = std::stod(ref_text);
  const double tol = ref == 0.0 ? 0.0 : 0.5000001 * std::pow(10.0, std::floor(std::log10(std::abs(ref))) - 5);
  if (std::abs(ours - ref) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": ours " << ours << " vs reference " << ref_text << " (tol " << tol << ")";
}

}  // namespace cairn::drivers::radar_test
