// Writes an MCAP recording with cairn's McapWriter plus a JSON manifest of what it contains, for
// check_mcap.mjs to verify with the reference @mcap/core reader.
//
// usage: mcap_js_fixture_writer none|zstd|lz4 OUT.mcap MANIFEST.json
//
// The recording exercises: several channels (with and without schema, with channel metadata), many
// chunks, a message bigger than the chunk size, an empty message, log times that go backwards and
// repeat, metadata records.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cairn/core/mcap_writer.h"
#include "sha256.h"

namespace {

using cairn::McapCompression;
using cairn::McapWriter;
using cairn::McapWriterOptions;
using cairn::Time;

std::vector<std::byte> make_payload(std::mt19937& rng, std::size_t size) {
  std::vector<std::byte> out(size);
  int level = static_cast<int>(rng() % 256);
  for (std::size_t i = 0; i < size; ++i) {
    if (i % 32 == 0) level = (level + static_cast<int>(rng() % 9)) % 256;
    out[i] = static_cast<std::byte>((level + static_cast<int>(rng() % 4)) & 0xFF);
  }
  return out;
}

std::span<const std::byte> as_bytes(const std::string& s) {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}

int run(const std::string& compression_name, const std::string& out_path, const std::string& manifest_path) {
  McapWriterOptions options;
  if (compression_name == "none") {
    options.compression = McapCompression::kNone;
  } else if (compression_name == "zstd") {
    options.compression = McapCompression::kZstd;
  } else if (compression_name == "lz4") {
    options.compression = McapCompression::kLz4;
  } else {
    std::cerr << "mcap_js_fixture_writer: unknown compression '" << compression_name << "'\n";
    return 2;
  }
  options.chunk_size_bytes = 32 << 10;
  options.chunk_max_duration = cairn::Duration::seconds(3600.0);

  nlohmann::json manifest;
  manifest["profile"] = options.profile;
  manifest["library"] = options.library;
  manifest["compression"] = compression_name == "none" ? "" : compression_name;

  McapWriter writer(out_path, options);
  struct ChannelSpec {
    std::string topic;
    std::string encoding;
    std::string schema_name;
    std::map<std::string, std::string> metadata;
    std::size_t typical_size;
  };
  const std::vector<ChannelSpec> specs = {
      {"/lidar/front/packets", "cdr", "cairn_msgs/RawPacket", {{"frame_id", "lidar_front"}}, 1206},
      {"/imu/data", "cdr", "cairn_msgs/Imu", {}, 64},
      {"/camera/image", "cdr", "cairn_msgs/Image", {{"width", "640"}, {"height", "480"}}, 20000},
      {"/diagnostics", "json", "", {{"note", "schemaless"}}, 180},
  };
  std::map<std::string, std::uint16_t> schema_ids;
  std::vector<std::uint16_t> channel_ids;
  nlohmann::json channels = nlohmann::json::array();
  nlohmann::json schemas = nlohmann::json::array();
  for (const ChannelSpec& spec : specs) {
    std::uint16_t schema_id = 0;
    if (!spec.schema_name.empty()) {
      const std::string text = "# IDL for " + spec.schema_name + "\nbytes data\n";
      schema_id = writer.add_schema(spec.schema_name, "ros2msg", as_bytes(text));
      schemas.push_back({{"id", schema_id}, {"name", spec.schema_name}, {"encoding", "ros2msg"},
                         {"sha256", cairn::mcap_js::sha256_hex(as_bytes(text))}});
    }
    const std::uint16_t id = writer.add_channel(spec.topic, spec.encoding, schema_id, spec.metadata);
    channel_ids.push_back(id);
    channels.push_back({{"id", id}, {"topic", spec.topic}, {"message_encoding", spec.encoding},
                        {"schema_id", schema_id}, {"metadata", spec.metadata}});
  }
  manifest["channels"] = channels;
  manifest["schemas"] = schemas;

  const std::map<std::string, std::string> session = {{"robot", "cairn-test"}, {"purpose", "mcap cross-check"}};
  writer.add_metadata("session", session);

  std::mt19937 rng(20240611);
  nlohmann::json messages = nlohmann::json::array();
  std::map<std::uint16_t, std::uint32_t> sequences;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::int64_t min_time = INT64_MAX;
  std::int64_t max_time = INT64_MIN;
  const std::int64_t base_ns = 1'700'000'000'000'000'000LL;
  std::int64_t previous = base_ns;
  for (int i = 0; i < 2500; ++i) {
    const std::size_t k = (i % 50 == 7) ? 2 : static_cast<std::size_t>(rng() % 4 == 0 ? 1 : (rng() % 2 == 0 ? 0 : 3));
    std::size_t size = specs[k].typical_size + rng() % 32;
    if (i == 1000) size = 100'000;  // bigger than a chunk
    if (i == 1001) size = 0;
    // Mostly increasing, sometimes 0-20 ms back, every 97th message a repeat of the previous time.
    std::int64_t t = base_ns + i * 500'000LL - static_cast<std::int64_t>(rng() % 5 == 0 ? rng() % 20 : 0) * 1'000'000LL;
    if (i % 97 == 0) t = previous;
    previous = t;
    const std::uint16_t ch = channel_ids[k];
    const auto data = make_payload(rng, size);
    const Time log_time = Time::from_ns(t);
    const Time publish_time = Time::from_ns(t - 1'000 * static_cast<std::int64_t>(rng() % 1000));
    if (!writer.write(ch, log_time, publish_time, data)) {
      std::cerr << "mcap_js_fixture_writer: write failed at message " << i << "\n";
      return 1;
    }
    messages.push_back({{"channel", ch},
                        {"topic", specs[k].topic},
                        {"sequence", sequences[ch]++},
                        {"log_time", std::to_string(t)},
                        {"publish_time", std::to_string(publish_time.ns())},
                        {"size", size},
                        {"sha256", cairn::mcap_js::sha256_hex(data)}});
    ++counts[ch];
    min_time = std::min(min_time, t);
    max_time = std::max(max_time, t);
    if (i == 1200) writer.add_metadata("midway", {{"index", std::to_string(i)}});
  }
  writer.close();
  const auto stats = writer.stats();
  if (stats.write_errors != 0) {
    std::cerr << "mcap_js_fixture_writer: " << stats.write_errors << " write errors\n";
    return 1;
  }
  manifest["messages"] = messages;
  manifest["metadata"] = nlohmann::json::array({{{"name", "session"}, {"entries", session}},
                                                {{"name", "midway"}, {"entries", {{"index", "1200"}}}}});
  nlohmann::json channel_counts = nlohmann::json::object();
  for (const auto& [ch, n] : counts) channel_counts[std::to_string(ch)] = n;
  for (std::uint16_t ch : channel_ids) {
    if (!channel_counts.contains(std::to_string(ch))) channel_counts[std::to_string(ch)] = 0;
  }
  manifest["statistics"] = {{"message_count", messages.size()},
                            {"chunk_count", stats.chunks},
                            {"schema_count", schemas.size()},
                            {"channel_count", channels.size()},
                            {"metadata_count", 2},
                            {"message_start_time", std::to_string(min_time)},
                            {"message_end_time", std::to_string(max_time)},
                            {"channel_message_counts", channel_counts}};
  manifest["file_size"] = stats.bytes_written;

  std::ofstream out(manifest_path);
  out << manifest.dump(1) << "\n";
  if (!out) {
    std::cerr << "mcap_js_fixture_writer: cannot write " << manifest_path << "\n";
    return 1;
  }
  std::cout << "mcap_js_fixture_writer: wrote " << out_path << " (" << stats.bytes_written << " bytes, "
            << messages.size() << " messages, " << stats.chunks << " chunks, " << compression_name << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: mcap_js_fixture_writer none|zstd|lz4 OUT.mcap MANIFEST.json\n";
    return 2;
  }
  try {
    return run(argv[1], argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::cerr << "mcap_js_fixture_writer: " << e.what() << "\n";
    return 1;
  }
}
