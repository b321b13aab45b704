// libFuzzer target: the bGeigie log line parser, and the writer's inverse. Any accepted reading must
// write back into a line that parses to the same counts and time (round trip), and never crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  auto parsed = cairn::drivers::parse_bgeigie_line(line, 1);
  if (!parsed.ok() || parsed->kind != cairn::drivers::BgeigieLineKind::kReading) return 0;
  std::string written;
  if (!cairn::drivers::append_bgeigie_line(parsed->reading, written).ok()) return 0;
  written.resize(written.size() - 2);  // "\r\n"
  auto again = cairn::drivers::parse_bgeigie_line(written, 1);
  if (!again.ok() || again->reading.time != parsed->reading.time ||
      again->reading.counts_per_minute != parsed->reading.counts_per_minute ||
      again->reading.total_counts != parsed->reading.total_counts || again->reading.model != parsed->reading.model) {
    std::abort();
  }
  return 0;
}
