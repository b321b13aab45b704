#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/core/mcap_reader.h"
#include "commands.h"

namespace cairn::cli {
namespace {

struct ChannelFacts {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  Time first = Time::max();
  Time last = Time::min();
};

int record_info(const std::filesystem::path& path, bool as_json) {
  const McapReader reader(path);
  std::map<std::uint16_t, ChannelFacts> facts;
  // Always scan: it gives byte counts and works on recordings cut short by a crash.
  const McapReadResult result = reader.read_messages([&](const McapMessageView& m) {
    ChannelFacts& f = facts[m.channel_id];
    ++f.messages;
    f.bytes += m.data.size();
    f.first = std::min(f.first, m.log_time);
    f.last = std::max(f.last, m.log_time);
    return true;
  });
  Time first = Time::max();
  Time last = Time::min();
  std::uint64_t total = 0;
  for (const auto& [id, f] : facts) {
    first = std::min(first, f.first);
    last = std::max(last, f.last);
    total += f.messages;
  }
  const double span_s = total > 0 ? (last - first).to_seconds() : 0.0;

  nlohmann::json j;
  j["file"] = path.string();
  j["size_bytes"] = reader.size_bytes();
  j["profile"] = reader.profile();
  j["library"] = reader.library();
  j["complete"] = result.complete;
  j["truncated"] = result.truncated;
  j["has_summary"] = reader.has_summary();
  j["chunks"] = result.chunks;
  j["messages"] = total;
  j["start_ns"] = total > 0 ? first.ns() : 0;
  j["end_ns"] = total > 0 ? last.ns() : 0;
  j["duration_s"] = span_s;
  if (reader.statistics()) j["summary_message_count"] = reader.statistics()->message_count;
  for (const McapChannel& c : reader.channels()) {
    const ChannelFacts f = facts.count(c.id) ? facts.at(c.id) : ChannelFacts{};
    const double channel_span = f.messages > 1 ? (f.last - f.first).to_seconds() : 0.0;
    j["channels"].push_back({{"id", c.id},
                             {"topic", c.topic},
                             {"encoding", c.message_encoding},
                             {"metadata", c.metadata},
                             {"messages", f.messages},
                             {"bytes", f.bytes},
                             {"rate_hz", channel_span > 0 ? static_cast<double>(f.messages - 1) / channel_span : 0.0}});
  }
  for (const McapMetadata& m : reader.metadata()) {
    if (m.name == "cairn.run") j["run"] = m.entries;
  }
  if (as_json) {
    fmt::print("{}\n", j.dump(2));
    return result.error.empty() || result.truncated ? 0 : 1;
  }
  fmt::print("{}: {} bytes, profile '{}', written by '{}'\n", path.string(), reader.size_bytes(), reader.profile(),
             reader.library());
  fmt::print("  {} messages in {} chunks over {:.3f} s{}{}\n", total, result.chunks, span_s,
             reader.has_summary() ? ", indexed" : ", no summary",
             result.truncated ? " — TRUNCATED (incomplete last record; everything before it is readable)" : "");
  if (total > 0) fmt::print("  log time {} .. {} ns\n", first.ns(), last.ns());
  fmt::print("  {:<4} {:<28} {:<18} {:>10} {:>14} {:>10}\n", "id", "topic", "encoding", "messages", "bytes", "rate");
  for (const auto& c : j["channels"]) {
    fmt::print("  {:<4} {:<28} {:<18} {:>10} {:>14} {:>7.1f} Hz\n", c["id"].get<int>(), c["topic"].get<std::string>(),
               c["encoding"].get<std::string>(), c["messages"].get<std::uint64_t>(), c["bytes"].get<std::uint64_t>(),
               c["rate_hz"].get<double>());
  }
  if (!result.error.empty() && !result.truncated) {
    fmt::print(stderr, "cairn record-info: {}\n", result.error);
    return 1;
  }
  return 0;
}

}  // namespace

void add_record_info_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("record-info",
                                 "Describe an MCAP recording: channels, message counts, time range, rates");
  auto path = std::make_shared<std::filesystem::path>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("file", *path, "MCAP file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", *json, "Print JSON instead of a table");
  cmd->footer("Reads every message (so byte counts and truncated recordings are handled); rates are\n"
              "(messages - 1) / (last - first log time) per channel.");
  cmd->callback([path, json, &run] { run = [path, json] { return record_info(*path, *json); }; });
}

}  // namespace cairn::cli
