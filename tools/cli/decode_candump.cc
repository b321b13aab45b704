// `cairn decode --sensor candump LOG --json OUT`: every frame of a candump -l log as one JSON object
// (raw fields plus the CiA 301 function/node of standard ids), in file order.

#include <cstdio>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/drivers/can/candump_log_source.h"
#include "cairn/drivers/can/canopen_cob_id.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

nlohmann::json frame_json(const drivers::CandumpLogFrame& f) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const drivers::CanFrame& frame = f.frame;
  std::string data;
  for (const std::uint8_t byte : frame.payload()) {
    data.push_back(kHex[byte >> 4]);
    data.push_back(kHex[byte & 0xF]);
  }
  nlohmann::json j;
  j["line"] = f.line_number;
  j["time_s"] = static_cast<double>(f.log_time.ns()) * 1e-9;
  j["time_ns"] = f.log_time.ns();
  j["interface"] = std::string(f.interface);
  j["id"] = frame.id;
  j["id_hex"] = frame.extended || frame.error ? fmt::format("{:08X}", frame.id) : fmt::format("{:03X}", frame.id);
  j["extended"] = frame.extended;
  j["rtr"] = frame.rtr;
  j["fd"] = frame.fd;
  j["error"] = frame.error;
  j["len"] = frame.len;
  j["data"] = data;
  if (frame.fd) j["fd_flags"] = frame.fd_flags;
  if (frame.raw_dlc != 0) j["raw_dlc"] = frame.raw_dlc;
  if (f.direction != 0) j["direction"] = std::string(1, f.direction);
  const drivers::CanopenCobId cob =
      frame.error ? drivers::CanopenCobId{} : drivers::classify_canopen_cob_id(frame.id, frame.extended);
  if (cob.function != drivers::CanopenFunction::kNotCanopen) {
    nlohmann::json c;
    c["function"] = drivers::to_string(cob.function);
    c["node_id"] = cob.node_id;
    if (cob.function == drivers::CanopenFunction::kHeartbeat && frame.len == 1 && !frame.rtr) {
      c["nmt_state"] = drivers::to_string(drivers::canopen_nmt_state_from_byte(frame.data[0]));
    }
    j["canopen"] = std::move(c);
  }
  return j;
}

}  // namespace

int decode_candump(const DecodeArguments& a) {
  if (!a.json) {
    fmt::print(stderr, "cairn decode: --sensor candump writes --json OUT only\n");
    return 2;
  }
  auto source = drivers::CandumpLogSource::open(a.input);
  if (!source) {
    fmt::print(stderr, "cairn decode: {}\n", source.error().message);
    return 1;
  }
  std::ofstream out(*a.json, std::ios::binary | std::ios::trunc);
  if (!out) {
    fmt::print(stderr, "cairn decode: cannot create {}\n", a.json->string());
    return 1;
  }
  out << "[";
  bool first = true;
  std::uint64_t bad_lines = 0;
  while (true) {
    auto next = (*source)->next();
    if (!next) {
      if (bad_lines < 10) fmt::print(stderr, "cairn decode: {}: {}\n", a.input.string(), next.error().message);
      ++bad_lines;
      continue;
    }
    if (!next->has_value()) break;
    out << (first ? "\n" : ",\n") << frame_json(**next).dump();
    first = false;
  }
  out << (first ? "]\n" : "\n]\n");
  out.flush();
  if (!out) {
    fmt::print(stderr, "cairn decode: writing {} failed\n", a.json->string());
    return 1;
  }
  const drivers::CandumpLogStats& stats = (*source)->stats();
  fmt::print(stderr, "cairn decode: {} frames from {} lines ({} extended, {} RTR, {} FD, {} error frames, {} malformed)\n",
             stats.frames, stats.lines, stats.extended_frames, stats.rtr_frames, stats.fd_frames, stats.error_frames,
             stats.malformed_lines);
  return bad_lines == 0 ? 0 : 1;
}

}  // namespace cairn::cli
