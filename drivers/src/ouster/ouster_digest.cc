#include "cairn/drivers/ouster/ouster_digest.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "cairn/drivers/ouster/ouster_scan_batcher.h"

namespace cairn::drivers {
namespace {

template <typename T>
void append_le(std::vector<std::byte>& out, T value, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) {
    out.push_back(static_cast<std::byte>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xFFU));
  }
}

template <typename T>
std::string md5_of_array(const std::vector<T>& values, std::size_t width, std::vector<std::byte>& scratch) {
  scratch.clear();
  scratch.reserve(values.size() * width);
  for (const T v : values) append_le(scratch, v, width);
  return Md5::hex_of(scratch);
}

}  // namespace

const std::string* OusterFieldDigest::find(std::string_view key) const {
  for (const auto& [k, v] : hashes) {
    if (k == key) return &v;
  }
  return nullptr;
}

OusterPacketDigester::OusterPacketDigester(OusterPacketFormat format) : format_(std::move(format)) {
  for (const char* k : {"TIMESTAMP", "ENCODER_COUNT", "MEASUREMENT_ID", "STATUS", "FRAME_ID"}) md5s_.emplace_back(k, Md5{});
  for (const auto& l : format_.fields()) md5s_.emplace_back(to_string(l.field), Md5{});
}

Result<void> OusterPacketDigester::add(std::span<const std::byte> packet) {
  auto header = format_.parse_header(packet);
  if (!header) return header.error();
  const int cols = format_.columns_per_packet();
  std::vector<OusterColumnHeader> columns;
  columns.reserve(static_cast<std::size_t>(cols));
  for (int c = 0; c < cols; ++c) columns.push_back(format_.column_header(packet, c));

  const auto hash_columns = [&](std::size_t slot, std::size_t width, auto get) {
    scratch_.clear();
    for (const auto& col : columns) append_le(scratch_, get(col), width);
    md5s_[slot].second.update(scratch_);
  };
  hash_columns(0, 8, [](const OusterColumnHeader& c) { return c.timestamp_ns; });
  hash_columns(1, 4, [](const OusterColumnHeader& c) { return c.encoder_count; });
  hash_columns(2, 2, [](const OusterColumnHeader& c) { return c.measurement_id; });
  hash_columns(3, 4, [](const OusterColumnHeader& c) { return c.status; });
  hash_columns(4, 2, [](const OusterColumnHeader& c) { return c.frame_id; });

  std::size_t slot = 5;
  for (const auto& l : format_.fields()) {
    scratch_.clear();
    for (int r = 0; r < format_.pixels_per_column(); ++r) {
      for (int c = 0; c < cols; ++c) {
        append_le(scratch_, OusterPacketFormat::field_value(packet, format_.pixel_offset(c, r), l), l.width_bytes);
      }
    }
    md5s_[slot++].second.update(scratch_);
  }
  return {};
}

OusterFieldDigest OusterPacketDigester::finish() {
  OusterFieldDigest d;
  for (auto& [k, m] : md5s_) d.hashes.emplace_back(k, m.finish_hex());
  return d;
}

OusterFieldDigest ouster_scan_digest(const OusterLidarScan& scan) {
  OusterFieldDigest d;
  std::vector<std::byte> scratch;
  d.hashes.emplace_back("FRAME_ID", std::to_string(scan.frame_id));
  d.hashes.emplace_back("TIMESTAMP", md5_of_array(scan.timestamp_ns, 8, scratch));
  d.hashes.emplace_back("STATUS", md5_of_array(scan.status, 8, scratch));
  d.hashes.emplace_back("MEASUREMENT_ID", md5_of_array(scan.measurement_id, 2, scratch));
  d.hashes.emplace_back("ENCODER_COUNT", md5_of_array(scan.encoder_count, 8, scratch));
  for (std::size_t i = 0; i < scan.fields.size(); ++i) {
    d.hashes.emplace_back(to_string(scan.field_names[i]),
                          md5_of_array(scan.fields[i], ouster_scan_field_width_bytes(scan.field_names[i]), scratch));
  }
  return d;
}

Result<OusterStreamDigest> ouster_stream_digest(const OusterMetadata& metadata,
                                                std::span<const std::vector<std::byte>> lidar_packets,
                                                std::size_t* rejected) {
  auto format = OusterPacketFormat::from_metadata(metadata);
  if (!format) return format.error();
  OusterPacketDigester digester(*format);
  OusterScanBatcher batcher(*format, metadata.columns_per_frame);
  OusterStreamDigest out;
  std::size_t bad = 0;
  for (const auto& p : lidar_packets) {
    if (!digester.add(p)) {
      ++bad;
      continue;
    }
    auto scan = batcher.add_packet(p);
    if (scan && scan->has_value()) out.scans.push_back(ouster_scan_digest(**scan));
  }
  if (auto last = batcher.flush()) out.scans.push_back(ouster_scan_digest(*last));
  out.packet_hash = digester.finish();
  if (rejected != nullptr) *rejected = bad;
  return out;
}

std::string to_json(const OusterStreamDigest& digest) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json packet = nlohmann::ordered_json::object();
  for (const auto& [k, v] : digest.packet_hash.hashes) packet[k] = v;
  j["packet_hash"] = packet;
  j["scans"] = nlohmann::ordered_json::array();
  for (const auto& s : digest.scans) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& [k, v] : s.hashes) o[k] = v;
    j["scans"].push_back(o);
  }
  return j.dump(4);
}

Result<OusterStreamDigest> parse_ouster_digest_json(std::string_view json_text) {
  const auto j = nlohmann::ordered_json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error{"ouster digest: not a JSON object"};
  const auto read_map = [](const nlohmann::ordered_json& o, const std::string& path) -> Result<OusterFieldDigest> {
    if (!o.is_object()) return Error{"ouster digest: " + path + ": expected an object"};
    OusterFieldDigest d;
    for (const auto& [k, v] : o.items()) {
      if (!v.is_string()) return Error{"ouster digest: " + path + "." + k + ": expected a string"};
      d.hashes.emplace_back(k, v.get<std::string>());
    }
    return d;
  };
  OusterStreamDigest out;
  if (!j.contains("packet_hash")) return Error{"ouster digest: packet_hash: missing"};
  auto ph = read_map(j["packet_hash"], "packet_hash");
  if (!ph) return ph.error();
  out.packet_hash = std::move(*ph);
  const char* scans_key = j.contains("scans") ? "scans" : "frames";
  if (j.contains(scans_key)) {
    const auto& arr = j[scans_key];
    if (!arr.is_array()) return Error{std::string("ouster digest: ") + scans_key + ": expected an array"};
    for (std::size_t i = 0; i < arr.size(); ++i) {
      auto s = read_map(arr[i], std::string(scans_key) + "[" + std::to_string(i) + "]");
      if (!s) return s.error();
      out.scans.push_back(std::move(*s));
    }
  }
  return out;
}

std::vector<std::string> compare_ouster_digests(const OusterStreamDigest& reference, const OusterStreamDigest& actual) {
  std::vector<std::string> diffs;
  const auto compare_map = [&](const OusterFieldDigest& ref, const OusterFieldDigest& act, const std::string& where) {
    for (const auto& [k, v] : ref.hashes) {
      const std::string* got = act.find(k);
      if (got == nullptr) {
        diffs.push_back(where + "." + k + ": missing");
      } else if (*got != v) {
        diffs.push_back(where + "." + k + ": expected " + v + ", got " + *got);
      }
    }
  };
  compare_map(reference.packet_hash, actual.packet_hash, "packet_hash");
  if (reference.scans.size() != actual.scans.size()) {
    diffs.push_back("scans: expected " + std::to_string(reference.scans.size()) + ", got " +
                    std::to_string(actual.scans.size()));
  }
  for (std::size_t i = 0; i < std::min(reference.scans.size(), actual.scans.size()); ++i) {
    compare_map(reference.scans[i], actual.scans[i], "scans[" + std::to_string(i) + "]");
  }
  return diffs;
}

}  // namespace cairn::drivers
