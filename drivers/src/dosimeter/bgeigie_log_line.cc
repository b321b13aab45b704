#include "cairn/drivers/dosimeter/bgeigie_log_line.h"

#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace cairn::drivers {
namespace {

constexpr std::size_t kMinimumFields = 13;  // sentence name .. GPS validity

Error error_at(std::size_t line_number, std::size_t column0, std::string_view what) {
  return Error{"line " + std::to_string(line_number) + ", column " + std::to_string(column0 + 1) + ": " +
               std::string(what)};
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::uint8_t xor_checksum(std::string_view body) {
  std::uint8_t sum = 0;
  for (const char c : body) sum ^= static_cast<std::uint8_t>(c);
  return sum;
}

template <typename T>
bool parse_number(std::string_view text, T& out) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// "2012-07-23T01:49:07Z": exactly this form, a real calendar date.
bool parse_utc(std::string_view text, Time& out) {
  if (text.size() != 20 || text[4] != '-' || text[7] != '-' || text[10] != 'T' || text[13] != ':' || text[16] != ':' ||
      text[19] != 'Z') {
    return false;
  }
  int year = 0;
  unsigned month = 0;
  unsigned day = 0;
  unsigned hour = 0;
  unsigned minute = 0;
  unsigned second = 0;
  if (!parse_number(text.substr(0, 4), year) || !parse_number(text.substr(5, 2), month) ||
      !parse_number(text.substr(8, 2), day) || !parse_number(text.substr(11, 2), hour) ||
      !parse_number(text.substr(14, 2), minute) || !parse_number(text.substr(17, 2), second)) {
    return false;
  }
  const std::chrono::year_month_day date{std::chrono::year{year}, std::chrono::month{month}, std::chrono::day{day}};
  // Nanoseconds since 1970 in 64 bits reach 2262: later years are corrupt data here.
  if (!date.ok() || year < 1970 || year > 2200 || hour > 23 || minute > 59 || second > 60) return false;  // 60: leap second
  const auto midnight = std::chrono::sys_days(date).time_since_epoch();
  const std::int64_t seconds = std::chrono::duration_cast<std::chrono::seconds>(midnight).count() + 3600LL * hour +
                               60LL * minute + second;
  out = Time::from_ns(seconds * 1'000'000'000LL);
  return true;
}

// ddmm.mmmm (or dddmm.mmmm) to degrees, sign from the hemisphere letter.
bool parse_coordinate(std::string_view value, std::string_view hemisphere, char positive, char negative, double limit,
                      double& out) {
  double v = 0.0;
  if (!parse_number(value, v) || !std::isfinite(v)) return false;
  v = std::fabs(v);  // some firmware writes "-8312.4727,W": the letter decides
  const double degrees = std::floor(v / 100.0);
  const double minutes = v - 100.0 * degrees;
  if (minutes >= 60.0) return false;
  const double magnitude = degrees + minutes / 60.0;
  if (magnitude > limit || hemisphere.size() != 1) return false;
  if (hemisphere[0] == positive) {
    out = magnitude;
  } else if (hemisphere[0] == negative) {
    out = -magnitude;
  } else {
    return false;
  }
  return true;
}

bool parse_flag(std::string_view text, bool& out) {
  if (text == "A") {
    out = true;
  } else if (text == "V") {
    out = false;
  } else {
    return false;
  }
  return true;
}

}  // namespace

Result<BgeigieLine> parse_bgeigie_line(std::string_view line, std::size_t line_number) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  BgeigieLine out;
  const std::size_t first = line.find_first_not_of(" \t");
  if (first == std::string_view::npos) return out;  // blank
  if (line[first] == '#') {
    out.kind = BgeigieLineKind::kComment;
    return out;
  }
  if (line[0] != '$') return error_at(line_number, 0, "not a bGeigie sentence; expected $BNRDD, $BMRDD or $BGRDD");
  const std::size_t star = line.find('*');
  if (star == std::string_view::npos) return error_at(line_number, line.size(), "no checksum; expected *HH at the end");
  if (line.size() < star + 3) return error_at(line_number, star + 1, "truncated checksum; expected two hex digits");
  const int high = hex_value(line[star + 1]);
  const int low = hex_value(line[star + 2]);
  if (high < 0 || low < 0) return error_at(line_number, star + 1, "malformed checksum; expected two hex digits");
  if (line.size() > star + 3) return error_at(line_number, star + 3, "characters after the checksum");
  const std::string_view body = line.substr(1, star - 1);
  const std::uint8_t expected = static_cast<std::uint8_t>(high * 16 + low);
  if (const std::uint8_t computed = xor_checksum(body); computed != expected) {
    std::array<char, 64> what{};
    std::snprintf(what.data(), what.size(), "checksum mismatch: the line says %02X, its bytes give %02X", expected,
                  computed);
    return error_at(line_number, star + 1, what.data());
  }

  std::array<std::string_view, kMinimumFields> fields{};
  std::array<std::size_t, kMinimumFields> columns{};
  std::size_t count = 0;
  std::size_t start = 0;
  while (count < kMinimumFields) {
    const std::size_t comma = body.find(',', start);
    columns[count] = 1 + start;
    fields[count++] = body.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (count < kMinimumFields) {
    return error_at(line_number, star, "too few fields: " + std::to_string(count) + ", a bGeigie sentence has at least " +
                                           std::to_string(kMinimumFields));
  }
  const auto bad = [&](std::size_t field, std::string_view what) { return error_at(line_number, columns[field], what); };

  BgeigieReading& r = out.reading;
  const std::string_view name = fields[0];
  if (name.size() != 5 || name[0] != 'B' || name.substr(2) != "RDD" || (name[1] != 'N' && name[1] != 'M' && name[1] != 'G')) {
    return bad(0, "unknown sentence '" + std::string(name) + "'; expected BNRDD, BMRDD or BGRDD");
  }
  r.model = name[1];
  if (!parse_number(fields[1], r.device_id)) return bad(1, "device id: expected an unsigned integer");
  if (!parse_utc(fields[2], r.time)) return bad(2, "time: expected a UTC date yyyy-mm-ddThh:mm:ssZ");
  if (!parse_number(fields[3], r.counts_per_minute)) return bad(3, "CPM: expected an unsigned integer");
  if (!parse_number(fields[4], r.counts_in_5_s)) return bad(4, "counts in 5 s: expected an unsigned integer");
  if (!parse_number(fields[5], r.total_counts)) return bad(5, "total counts: expected an unsigned integer");
  if (!parse_flag(fields[6], r.counts_valid)) return bad(6, "CPM validity: expected A or V");
  if (!parse_coordinate(fields[7], fields[8], 'N', 'S', 90.0, r.position.latitude_deg)) {
    return bad(7, "latitude: expected ddmm.mmmm and N or S");
  }
  if (!parse_coordinate(fields[9], fields[10], 'E', 'W', 180.0, r.position.longitude_deg)) {
    return bad(9, "longitude: expected dddmm.mmmm and E or W");
  }
  if (!parse_number(fields[11], r.position.altitude_m) || !std::isfinite(r.position.altitude_m)) {
    return bad(11, "altitude: expected a number of metres");
  }
  if (!parse_flag(fields[12], r.position.valid)) return bad(12, "GPS validity: expected A or V");
  out.kind = BgeigieLineKind::kReading;
  return out;
}

Result<void> append_bgeigie_line(const BgeigieReading& r, std::string& out, std::string_view tail) {
  if (r.model != 'N' && r.model != 'M' && r.model != 'G') return Error{"append_bgeigie_line: model must be N, M or G"};
  if (r.time.ns() < 0) return Error{"append_bgeigie_line: time before the Unix epoch"};
  const BgeigiePosition& p = r.position;
  if (!std::isfinite(p.latitude_deg) || !std::isfinite(p.longitude_deg) || !std::isfinite(p.altitude_m) ||
      std::fabs(p.latitude_deg) > 90.0 || std::fabs(p.longitude_deg) > 180.0) {
    return Error{"append_bgeigie_line: position not finite or out of range"};
  }
  if (tail.find_first_of("*$\r\n") != std::string_view::npos) {
    return Error{"append_bgeigie_line: the trailing fields hold '*', '$' or a line break"};
  }
  const auto seconds = std::chrono::sys_seconds(std::chrono::seconds(r.time.ns() / 1'000'000'000LL));
  const auto day = std::chrono::floor<std::chrono::days>(seconds);
  const std::chrono::year_month_day date{day};
  const std::chrono::hh_mm_ss clock{seconds - day};
  // Positions in units of 1e-4 arc minutes, so rounding carries into the degrees.
  const auto coordinate = [](double degrees, int degree_digits, char* buffer, std::size_t size) {
    const long long units = std::llround(std::fabs(degrees) * 60.0 * 1e4);
    std::snprintf(buffer, size, "%0*lld%02lld.%04lld", degree_digits, units / 600000, (units % 600000) / 10000,
                  units % 10000);
  };
  std::array<char, 80> latitude{};
  std::array<char, 80> longitude{};
  coordinate(p.latitude_deg, 2, latitude.data(), latitude.size());
  coordinate(p.longitude_deg, 3, longitude.data(), longitude.size());
  std::array<char, 256> body{};
  const int n = std::snprintf(
      body.data(), body.size(), "B%cRDD,%u,%04d-%02u-%02uT%02lld:%02lld:%02lldZ,%u,%u,%llu,%c,%s,%c,%s,%c,%.2f,%c,%.*s",
      r.model, r.device_id, static_cast<int>(date.year()), static_cast<unsigned>(date.month()),
      static_cast<unsigned>(date.day()), static_cast<long long>(clock.hours().count()),
      static_cast<long long>(clock.minutes().count()), static_cast<long long>(clock.seconds().count()),
      r.counts_per_minute, r.counts_in_5_s, static_cast<unsigned long long>(r.total_counts), r.counts_valid ? 'A' : 'V',
      latitude.data(), p.latitude_deg < 0.0 ? 'S' : 'N', longitude.data(), p.longitude_deg < 0.0 ? 'W' : 'E',
      p.altitude_m, p.valid ? 'A' : 'V', static_cast<int>(tail.size()), tail.data());
  if (n < 0 || static_cast<std::size_t>(n) >= body.size()) return Error{"append_bgeigie_line: sentence too long"};
  const std::string_view sentence(body.data(), static_cast<std::size_t>(n));
  std::array<char, 8> checksum{};
  std::snprintf(checksum.data(), checksum.size(), "*%02X\r\n", xor_checksum(sentence));
  out.push_back('$');
  out.append(sentence);
  out.append(checksum.data());
  return {};
}

}  // namespace cairn::drivers
