#pragma once
// The `candump -l` log line format (protocols.md §4.6, as printed by can-utils' candump):
//
//   (1700000000.123456) can0 185#E803000010270000        classic, 3-digit standard id
//   (1728458489.567252) can0 00D540A0#0000000000F7FF20   8-digit id = 29-bit extended
//   (0000000001.000000) vcan0 123#R  /  123#R7           remote request (optional length digit)
//   (0000000001.000000) can0 123#1122334455667788_E      raw DLC 9..15 of an 8-byte frame
//   (0000000001.000000) can0 123##1112233                CAN FD: flags nibble (BRS=1, ESI=2), data
//   (0000000001.000000) can0 20000080#0000000000000000   error frame (8 digits incl. CAN_ERR_FLAG)
//
// optionally followed by " T" / " R" (candump -x), nanosecond timestamps (9 fraction digits), several
// spaces before a right-aligned interface name, a trailing '\r', and "DROPCOUNT: ..." lines. Hex is
// accepted in either case; data bytes may be separated by '.' (as can-utils accepts).
//
// Pure functions: no I/O, no allocation on success (the error path allocates its message). The
// interface name in a parsed record is a view into the caller's line.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/can_frame.h"

namespace cairn::drivers {

struct CandumpRecord {
  Time timestamp;                     // as written: ns since the Unix epoch (candump prints wall clock)
  std::string_view interface;         // "can0"; a view into the parsed line (or the caller's string)
  CanFrame frame;
  char direction = 0;                 // 'T' (transmitted), 'R' (received) with candump -x, else 0
  std::uint8_t fraction_digits = 6;   // 6 (µs, the default) or 9 (ns); used when writing
};

enum class CandumpLineKind : std::uint8_t {
  kFrame,      // `record` holds the frame
  kDropCount,  // "DROPCOUNT: dropped N CAN frames ..."; `dropped_frames` = N (0 if unreadable)
  kBlank,      // empty or whitespace-only line
};

struct CandumpLine {
  CandumpLineKind kind = CandumpLineKind::kBlank;
  CandumpRecord record;
  std::uint64_t dropped_frames = 0;
};

// Parses one line (without its '\n'). line_number (1-based) only goes into the error message, which
// reads "line 12, column 25: <what>; expected <form>".
Result<CandumpLine> parse_candump_line(std::string_view line, std::size_t line_number);

// Appends one log line (with '\n') in candump's own spelling: upper-case hex, 3/8-digit ids, seconds
// zero-padded to 10 digits, `fraction_digits` fraction digits. interface_width right-aligns the name
// as candump does when it logs several interfaces. Error (nothing appended) for a timestamp before the
// epoch, an empty interface name or one with whitespace, fraction_digits other than 6 or 9, or a frame
// encode_wire_frame() would refuse.
Result<void> append_candump_line(const CandumpRecord& record, std::string& out, std::size_t interface_width = 0);

}  // namespace cairn::drivers
