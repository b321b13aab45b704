#include "cairn/drivers/carmen/carmen_log_reader.h"

#include <zlib.h>

#include <array>
#include <utility>

namespace cairn::drivers {

Result<CarmenLog> parse_carmen_log(std::string_view text, const CarmenLogReaderOptions& options) {
  CarmenLog log;
  CarmenLogCounts& counts = log.counts;
  bool previous_message_was_laser = false;
  std::size_t line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view raw = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    ++counts.lines;
    Result<CarmenLine> parsed = parse_carmen_line(raw, line_number, options.parse);
    if (!parsed) {
      if (!options.skip_malformed_lines) return parsed.error();
      if (counts.malformed++ == 0) log.first_malformed_message = parsed.error().message;
      continue;
    }
    CarmenLine& line = *parsed;
    switch (line.kind) {
      case CarmenLineKind::kLaser:
        (line.laser.format == CarmenLaserFormat::kFlaser ? counts.flaser : counts.robotlaser1)++;
        log.odometry_before_scan.push_back(log.odometry.size());
        log.scans.push_back(std::move(line.laser));
        previous_message_was_laser = true;
        continue;
      case CarmenLineKind::kOdometry:
        if (previous_message_was_laser && options.odometry_after_laser_is_reference) {
          ++counts.reference_odometry;
          log.reference_odometry.push_back(std::move(line.odometry));
        } else {
          ++counts.odometry;
          log.odometry.push_back(std::move(line.odometry));
        }
        break;
      case CarmenLineKind::kParam:
        ++counts.params;
        log.params[line.param_name] = line.param_value;
        break;
      case CarmenLineKind::kComment:
        ++counts.comments;
        continue;  // comments and blank lines do not separate a laser line from its ODOM line
      case CarmenLineKind::kBlank:
        ++counts.blank;
        continue;
      case CarmenLineKind::kOther:
        ++counts.other;
        ++counts.other_by_name[line.message_name];
        break;
    }
    previous_message_was_laser = false;
  }
  return log;
}

Result<CarmenLog> read_carmen_log(const std::string& path, const CarmenLogReaderOptions& options) {
  // gzread reads plain files transparently, so one path serves .log and .log.gz.
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) return Error{"cannot open CARMEN log '" + path + "'"};
  std::string text;
  std::array<char, 1 << 16> buffer{};
  for (;;) {
    const int n = gzread(file, buffer.data(), static_cast<unsigned>(buffer.size()));
    if (n < 0) {
      int code = 0;
      const char* message = gzerror(file, &code);
      std::string what = message != nullptr ? message : "unknown error";
      gzclose(file);
      return Error{"cannot read CARMEN log '" + path + "': " + what};
    }
    if (n == 0) break;
    text.append(buffer.data(), static_cast<std::size_t>(n));
  }
  // A truncated gzip stream ends without an error from gzread on some zlib versions; gzclose reports it.
  const int close_status = gzclose(file);
  if (close_status != Z_OK && close_status != Z_BUF_ERROR) {
    return Error{"cannot read CARMEN log '" + path + "': gzclose failed (" + std::to_string(close_status) + ")"};
  }
  if (close_status == Z_BUF_ERROR) return Error{"CARMEN log '" + path + "' is a truncated gzip stream"};
  return parse_carmen_log(text, options);
}

}  // namespace cairn::drivers
