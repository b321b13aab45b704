#pragma once
// Reads a whole CARMEN log file, plain text or gzip (detected from the bytes, not the name), into
// scans and odometry in file order. Start-up/offline code: the file is read at once.
//
// The Radish "corrected" logs (GMapping output) write, directly after every laser line, an ODOM line
// that repeats the corrected (reference) pose rather than odometry. With
// `odometry_after_laser_is_reference` (default on) such a line goes to `reference_odometry` instead of
// `odometry`, so a SLAM front end reading `odometry` never sees the answer. Set it off for raw logs
// (e.g. the benchmark .clf files), where that ODOM line is genuine odometry.
//
// A malformed line stops reading with an Error naming its line number, unless `skip_malformed_lines`
// is set, in which case it is counted in `counts.malformed` (and the first message kept).

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/drivers/carmen/carmen_log_line.h"

namespace cairn::drivers {

struct CarmenLogCounts {
  std::size_t lines = 0;
  std::size_t flaser = 0;
  std::size_t robotlaser1 = 0;
  std::size_t odometry = 0;            // ODOM lines kept as odometry
  std::size_t reference_odometry = 0;  // ODOM lines right after a laser line (see above)
  std::size_t params = 0;
  std::size_t comments = 0;
  std::size_t blank = 0;
  std::size_t other = 0;               // NEFF, SYNC, ... (by name in `other_by_name`)
  std::size_t malformed = 0;
  std::map<std::string, std::size_t> other_by_name;
};

struct CarmenLog {
  std::vector<CarmenLaser> scans;               // file order
  std::vector<CarmenOdometry> odometry;         // file order (NOT time-sorted: some logs are not)
  std::vector<CarmenOdometry> reference_odometry;
  // For scan i, odometry[0 .. odometry_before_scan[i]) precede it in the file: association by file
  // order when timestamps are missing, quantised or not increasing.
  std::vector<std::size_t> odometry_before_scan;
  std::map<std::string, std::string> params;    // last value wins
  CarmenLogCounts counts;
  std::string first_malformed_message;          // only with skip_malformed_lines
};

struct CarmenLogReaderOptions {
  CarmenParseOptions parse;
  bool odometry_after_laser_is_reference = true;
  bool skip_malformed_lines = false;
};

// Parses log text already in memory (uncompressed).
Result<CarmenLog> parse_carmen_log(std::string_view text, const CarmenLogReaderOptions& options = {});

// Reads `path` (plain or gzip) and parses it. Error if the file cannot be opened or decompressed.
Result<CarmenLog> read_carmen_log(const std::string& path, const CarmenLogReaderOptions& options = {});

}  // namespace cairn::drivers
