// `cairn decode --sensor bgeigie LOG --json OUT`: every reading of a Safecast bGeigie log (the
// dosimeter's serial output or its SD-card file) as one JSON object, in file order, with the dose rate
// at the LND 7317 calibration. Damaged lines are reported (the first ten) and counted; the exit code is
// then 1, but every good line is still written.

#include <cstdint>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

nlohmann::json reading_json(const drivers::BgeigieReading& r, std::size_t line) {
  nlohmann::json j;
  j["line"] = line;
  j["model"] = std::string(1, r.model);
  j["device_id"] = r.device_id;
  j["time_ns"] = r.time.ns();
  j["time_s"] = static_cast<double>(r.time.ns()) * 1e-9;
  j["cpm"] = r.counts_per_minute;
  j["counts_5s"] = r.counts_in_5_s;
  j["total_counts"] = r.total_counts;
  j["cpm_valid"] = r.counts_valid;
  j["dose_rate_usv_h"] = r.dose_rate_usv_per_h();
  j["latitude_deg"] = r.position.latitude_deg;
  j["longitude_deg"] = r.position.longitude_deg;
  j["altitude_m"] = r.position.altitude_m;
  j["gps_valid"] = r.position.valid;
  return j;
}

}  // namespace

int decode_bgeigie(const DecodeArguments& a) {
  if (!a.json) {
    fmt::print(stderr, "cairn decode: --sensor bgeigie writes --json OUT only\n");
    return 2;
  }
  std::ifstream in(a.input, std::ios::binary);
  if (!in) {
    fmt::print(stderr, "cairn decode: cannot open {}\n", a.input.string());
    return 1;
  }
  std::ofstream out(*a.json, std::ios::binary | std::ios::trunc);
  if (!out) {
    fmt::print(stderr, "cairn decode: cannot create {}\n", a.json->string());
    return 1;
  }
  out << "[";
  bool first = true;
  std::string line;
  std::size_t number = 0;
  std::uint64_t readings = 0;
  std::uint64_t comments = 0;
  std::uint64_t bad_lines = 0;
  while (std::getline(in, line)) {
    ++number;
    const Result<drivers::BgeigieLine> parsed = drivers::parse_bgeigie_line(line, number);
    if (!parsed) {
      if (bad_lines < 10) fmt::print(stderr, "cairn decode: {}: {}\n", a.input.string(), parsed.error().message);
      ++bad_lines;
      continue;
    }
    if (parsed->kind == drivers::BgeigieLineKind::kComment) ++comments;
    if (parsed->kind != drivers::BgeigieLineKind::kReading) continue;
    out << (first ? "\n" : ",\n") << reading_json(parsed->reading, number).dump();
    first = false;
    ++readings;
  }
  out << (first ? "]\n" : "\n]\n");
  out.flush();
  if (!out) {
    fmt::print(stderr, "cairn decode: writing {} failed\n", a.json->string());
    return 1;
  }
  fmt::print(stderr, "cairn decode: {} readings from {} lines ({} comments, {} malformed)\n", readings, number, comments,
             bad_lines);
  return bad_lines == 0 ? 0 : 1;
}

}  // namespace cairn::cli
