#pragma once
// The Safecast bGeigie dosimeter's log line (../shared/data/radiation-safecast-bgeigie/SOURCE.md): an
// NMEA-like sentence every 5 s on the device's serial port and in its SD-card log,
//
//   $BNRDD,202,2012-07-23T01:49:07Z,33,4,34,A,4232.4106,N,-8312.4727,W,224.70,A,300,5*7A
//    |     |   |                    |  | |  | |         | |          | |      | ...     checksum
//    |     |   time (UTC, ISO 8601) |  | |  | latitude  N/S longitude E/W alt m GPS valid (A/V)
//    |     device id                |  | |  CPM valid (A/V)
//    sentence: BNRDD Nano, BMRDD Mini, BGRDD classic
//                                   CPM, counts in the last 5 s, total counts
//
// followed by device-specific fields up to '*' and two hex digits: the XOR of every byte between '$'
// and '*'. Lines starting with '#' are headers and comments. Positions are ddmm.mmmm / dddmm.mmmm;
// some firmware writes a minus sign as well as the hemisphere letter ("-8312.4727,W"): the letter
// decides. Dose rate is not in the line: the tube's calibration converts (LND 7317 on Cs-137: 334 CPM
// per µSv/h, Safecast's figure).
//
// Pure functions: no I/O, no allocation on success (the error path allocates its message).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "cairn/core/result.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

inline constexpr double kLnd7317CpmPerMicrosievertPerHour = 334.0;

struct BgeigiePosition {
  double latitude_deg = 0.0;   // north positive
  double longitude_deg = 0.0;  // east positive
  double altitude_m = 0.0;
  bool valid = false;          // the GPS's own validity flag (A)
};

struct BgeigieReading {
  char model = 'N';                      // 'N' Nano, 'M' Mini, 'G' classic (from the sentence name)
  std::uint32_t device_id = 0;
  Time time;                             // ns since the Unix epoch, UTC (the device's GPS clock)
  std::uint32_t counts_per_minute = 0;
  std::uint32_t counts_in_5_s = 0;
  std::uint64_t total_counts = 0;
  bool counts_valid = false;             // the CPM validity flag (A): false while the minute fills
  BgeigiePosition position;

  // Dose rate from the CPM with the tube's calibration.
  double dose_rate_usv_per_h(double cpm_per_usv_per_h = kLnd7317CpmPerMicrosievertPerHour) const {
    return static_cast<double>(counts_per_minute) / cpm_per_usv_per_h;
  }
};

enum class BgeigieLineKind : std::uint8_t {
  kReading,  // `reading` holds the sentence
  kComment,  // '#' header or comment
  kBlank,    // empty or whitespace-only
};

struct BgeigieLine {
  BgeigieLineKind kind = BgeigieLineKind::kBlank;
  BgeigieReading reading;
};

// Parses one line (without its '\n'; a trailing '\r' is allowed). line_number (1-based) only goes into
// the error message: "line 12, column 25: <what>". Errors: not a $BxRDD sentence, a missing, malformed
// or wrong checksum, anything after it, a field that is missing, empty where a number is needed, not a
// number, out of range (minutes >= 60, latitude > 90 deg, a calendar date that does not exist or lies
// outside 1970-2200), or a
// validity flag / hemisphere letter other than the ones above.
Result<BgeigieLine> parse_bgeigie_line(std::string_view line, std::size_t line_number);

// Appends one sentence (with "\r\n") as a bGeigie Nano writes it: time to the second, positions as
// ddmm.mmmm, altitude with 2 decimals, the trailing fields `tail` (e.g. "300,5": satellites / HDOP
// fields, written as given), and its checksum. Error (nothing appended) for a time before the epoch,
// a model other than N/M/G, a non-finite position or a tail holding '*', '$' or a line break.
Result<void> append_bgeigie_line(const BgeigieReading& reading, std::string& out, std::string_view tail = "0,0");

}  // namespace cairn::drivers
