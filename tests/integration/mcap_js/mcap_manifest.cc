// Writes the manifest check_mcap.mjs expects for a recording made by cairnd: the messages (topic,
// sequence, times, size, sha256) come from the recording cairnd replayed (CONTENT.mcap), so the check
// proves cairnd's recorder wrote exactly what it was fed; channel ids, metadata and the chunk count come
// from the file under test.
//
// usage: mcap_manifest CONTENT.mcap RECORDED.mcap MANIFEST.json
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "cairn/core/mcap_reader.h"
#include "sha256.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: mcap_manifest CONTENT.mcap RECORDED.mcap MANIFEST.json\n";
    return 2;
  }
  const cairn::McapReader content(argv[1]);
  const cairn::McapReader recorded(argv[2]);
  std::map<std::string, std::uint16_t> recorded_id;
  nlohmann::json channels = nlohmann::json::array();
  for (const cairn::McapChannel& c : recorded.channels()) {
    recorded_id[c.topic] = c.id;
    channels.push_back({{"id", c.id}, {"topic", c.topic}, {"message_encoding", c.message_encoding},
                        {"schema_id", c.schema_id}, {"metadata", c.metadata}});
  }
  nlohmann::json messages = nlohmann::json::array();
  std::map<std::uint16_t, std::uint32_t> sequences;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::int64_t min_time = INT64_MAX;
  std::int64_t max_time = INT64_MIN;
  bool unknown_topic = false;
  const auto result = content.read_messages_indexed([&](const cairn::McapMessageView& m) {
    const std::string topic = content.channel(m.channel_id)->topic;
    if (!recorded_id.count(topic)) {
      unknown_topic = true;
      return false;
    }
    const std::uint16_t id = recorded_id[topic];
    messages.push_back({{"channel", id},
                        {"topic", topic},
                        {"sequence", sequences[id]++},
                        {"log_time", std::to_string(m.log_time.ns())},
                        {"publish_time", std::to_string(m.publish_time.ns())},
                        {"size", m.data.size()},
                        {"sha256", cairn::mcap_js::sha256_hex(m.data)}});
    ++counts[id];
    min_time = std::min(min_time, m.log_time.ns());
    max_time = std::max(max_time, m.log_time.ns());
    return true;
  });
  if (unknown_topic || !result.error.empty()) {
    std::cerr << "mcap_manifest: content does not match the recorded channels " << result.error << "\n";
    return 1;
  }
  nlohmann::json channel_counts = nlohmann::json::object();
  for (const auto& [topic, id] : recorded_id) channel_counts[std::to_string(id)] = counts[id];
  nlohmann::json metadata = nlohmann::json::array();
  for (const cairn::McapMetadata& m : recorded.metadata()) metadata.push_back({{"name", m.name}, {"entries", m.entries}});
  nlohmann::json manifest;
  manifest["profile"] = recorded.profile();
  manifest["library"] = recorded.library();
  manifest["compression"] = recorded.chunk_indexes().empty() ? "" : recorded.chunk_indexes().front().compression;
  manifest["channels"] = channels;
  manifest["schemas"] = nlohmann::json::array();
  manifest["messages"] = messages;
  manifest["metadata"] = metadata;
  manifest["statistics"] = {{"message_count", messages.size()},
                            {"chunk_count", recorded.chunk_indexes().size()},
                            {"schema_count", 0},
                            {"channel_count", channels.size()},
                            {"metadata_count", metadata.size()},
                            {"message_start_time", std::to_string(min_time)},
                            {"message_end_time", std::to_string(max_time)},
                            {"channel_message_counts", channel_counts}};
  manifest["file_size"] = recorded.size_bytes();
  std::ofstream(argv[3]) << manifest.dump(1) << "\n";
  return 0;
}
