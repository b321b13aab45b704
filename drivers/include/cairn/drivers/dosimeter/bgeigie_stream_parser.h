#pragma once
// Splits a bGeigie's serial byte stream (read() chunks of any size) into log lines and parses each
// (bgeigie_log_line.h). A line may straddle chunks; it is parsed when its '\n' arrives and stamped with
// the receive time of that chunk (the device's own time is its GPS clock, invalid indoors). A line
// longer than kBgeigieMaxLineBytes (no valid sentence is: ~120 bytes) is discarded up to its '\n' and
// counted; a line that does not parse is counted with its 1-based line number in last_error, and the
// stream goes on with the next line. Comments and blank lines are counted, not delivered.
//
// Allocation: the line buffer at construction; the error path allocates its message. Thread-safety:
// none; one parser per stream.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "cairn/core/time.h"
#include "cairn/drivers/dosimeter/bgeigie_log_line.h"

namespace cairn::drivers {

inline constexpr std::size_t kBgeigieMaxLineBytes = 256;

struct BgeigieStreamCounters {
  std::uint64_t lines = 0;      // every '\n'-terminated line
  std::uint64_t readings = 0;   // delivered
  std::uint64_t comments = 0;   // '#' lines and blank lines
  std::uint64_t rejected = 0;   // did not parse
  std::uint64_t overlong = 0;   // longer than kBgeigieMaxLineBytes (also in rejected)
  std::string last_error;       // "line N, column C: ..." of the newest rejection
};

class BgeigieReadingSink {
 public:
  virtual ~BgeigieReadingSink() = default;
  virtual void on_reading(const BgeigieReading& reading, Time receive_time) = 0;
};

class BgeigieStreamParser {
 public:
  BgeigieStreamParser();
  void feed(std::span<const std::byte> bytes, Time receive_time, BgeigieReadingSink& sink);
  const BgeigieStreamCounters& counters() const { return counters_; }

 private:
  void finish_line(Time receive_time, BgeigieReadingSink& sink);

  std::string line_;
  bool overlong_ = false;
  BgeigieStreamCounters counters_;
};

}  // namespace cairn::drivers
