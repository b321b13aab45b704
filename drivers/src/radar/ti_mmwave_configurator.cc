#include "cairn/drivers/radar/ti_mmwave_configurator.h"

#include <array>
#include <span>
#include <string_view>

#include <fmt/format.h>

namespace cairn::drivers {

namespace {

constexpr std::string_view kPrompt = "mmwDemo:/>";

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view strip_prompts(std::string_view s) {
  for (;;) {
    s = trim(s);
    if (s.substr(0, kPrompt.size()) != kPrompt) return s;
    s.remove_prefix(kPrompt.size());
  }
}

}  // namespace

const char* to_string(TiMmwaveCommandReply::Outcome outcome) {
  switch (outcome) {
    case TiMmwaveCommandReply::Outcome::kDone: return "Done";
    case TiMmwaveCommandReply::Outcome::kIgnored: return "Ignored";
    case TiMmwaveCommandReply::Outcome::kError: return "Error";
    case TiMmwaveCommandReply::Outcome::kTimeout: return "timeout";
  }
  return "unknown";
}

bool TiMmwaveConfigureReport::all_done() const {
  for (const auto& r : replies) {
    if (r.outcome != TiMmwaveCommandReply::Outcome::kDone && r.outcome != TiMmwaveCommandReply::Outcome::kIgnored) {
      return false;
    }
  }
  return true;
}

TiMmwaveConfigurator::TiMmwaveConfigurator(SerialPort& cli_port, TiMmwaveConfiguratorOptions options)
    : port_(cli_port), options_(options) {}

TiMmwaveCommandReply TiMmwaveConfigurator::send(const TiMmwaveCliCommand& command) {
  TiMmwaveCommandReply reply;
  reply.command_line = command.to_line();
  std::array<std::byte, 512> buf{};
  // Drop anything left over from an earlier command.
  for (int i = 0; i < 64; ++i) {
    const ReceiveResult r = port_.read(buf, Duration());
    if (!r.ok() || r.bytes == 0) break;
  }
  const std::string line = reply.command_line + "\n";
  const auto written = port_.write(std::as_bytes(std::span<const char>(line.data(), line.size())), options_.write_timeout);
  if (!written.ok() || *written != line.size()) {
    reply.outcome = TiMmwaveCommandReply::Outcome::kError;
    reply.reply_lines.push_back(written.ok() ? "short write" : written.error().message);
    return reply;
  }
  const Time deadline = monotonic_now() + options_.reply_timeout;
  std::string pending;
  bool echo_seen = false;
  for (;;) {
    std::size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string_view l = strip_prompts(std::string_view(pending).substr(0, nl));
      std::string text(l);
      pending.erase(0, nl + 1);
      if (text.empty()) continue;
      if (!echo_seen && text == reply.command_line) {
        echo_seen = true;
        continue;
      }
      if (text == "Done") {
        reply.outcome = TiMmwaveCommandReply::Outcome::kDone;
        return reply;
      }
      reply.reply_lines.push_back(text);
      if (text.rfind("Error", 0) == 0 || text.find("not recognized as a CLI command") != std::string::npos) {
        reply.outcome = TiMmwaveCommandReply::Outcome::kError;
        return reply;
      }
      if (text.rfind("Ignored", 0) == 0) {
        reply.outcome = TiMmwaveCommandReply::Outcome::kIgnored;
        return reply;
      }
    }
    const Time now = monotonic_now();
    if (now >= deadline) {
      if (!trim(pending).empty()) reply.reply_lines.emplace_back(strip_prompts(pending));
      reply.outcome = TiMmwaveCommandReply::Outcome::kTimeout;
      return reply;
    }
    const ReceiveResult r = port_.read(buf, deadline - now);
    if (r.status == ReceiveStatus::kDisconnected || r.status == ReceiveStatus::kError) {
      reply.outcome = TiMmwaveCommandReply::Outcome::kError;
      reply.reply_lines.push_back(fmt::format("serial port {}: {}", port_.device_path(), to_string(r.status)));
      return reply;
    }
    pending.append(reinterpret_cast<const char*>(buf.data()), r.bytes);
  }
}

Result<void> TiMmwaveConfigurator::configure(const std::vector<TiMmwaveCliCommand>& commands, TiMmwaveConfigureReport* report) {
  TiMmwaveConfigureReport local;
  TiMmwaveConfigureReport& rep = report != nullptr ? *report : local;
  rep.replies.clear();
  std::string first_failure;
  for (const TiMmwaveCliCommand& c : commands) {
    rep.replies.push_back(send(c));
    const TiMmwaveCommandReply& r = rep.replies.back();
    if (r.outcome == TiMmwaveCommandReply::Outcome::kDone || r.outcome == TiMmwaveCommandReply::Outcome::kIgnored) continue;
    if (first_failure.empty()) {
      std::string said;
      for (const auto& l : r.reply_lines) said += (said.empty() ? "" : " | ") + l;
      first_failure = r.outcome == TiMmwaveCommandReply::Outcome::kTimeout
                          ? fmt::format("TI mmWave CLI on {}: no reply to '{}' within {} ms{}", port_.device_path(),
                                        r.command_line, options_.reply_timeout.ns() / 1000000,
                                        said.empty() ? "" : " (got: " + said + ")")
                          : fmt::format("TI mmWave CLI on {}: '{}' failed: {}", port_.device_path(), r.command_line, said);
    }
    if (options_.stop_on_error) break;
  }
  if (!first_failure.empty()) return Error{first_failure};
  return {};
}

}  // namespace cairn::drivers
