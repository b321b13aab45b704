// libFuzzer target: the candump log line parser, and the writer's inverse. Any accepted line must
// format back into a line that parses to the same frame (round trip), and never crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "cairn/drivers/can/candump_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  auto parsed = cairn::drivers::parse_candump_line(line, 1);
  if (!parsed.ok() || parsed->kind != cairn::drivers::CandumpLineKind::kFrame) return 0;
  std::string written;
  if (!cairn::drivers::append_candump_line(parsed->record, written).ok()) return 0;
  written.pop_back();  // '\n'
  auto again = cairn::drivers::parse_candump_line(written, 1);
  if (!again.ok() || !(again->record.frame == parsed->record.frame) ||
      again->record.timestamp != parsed->record.timestamp || again->record.interface != parsed->record.interface) {
    std::abort();
  }
  return 0;
}
