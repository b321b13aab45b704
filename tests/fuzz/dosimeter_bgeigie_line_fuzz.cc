// libFuzzer target: the bGeigie log line parser, and the writer's inverse. Any accepted reading must
// write back into a line that parses to the same counts and time (round trip), and never crash. The
// same bytes also go through the serial stream parser in chunks (its line counts must add up).
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

#include "cairn/drivers/dosimeter/bgeigie_log_line.h"
#include "cairn/drivers/dosimeter/bgeigie_stream_parser.h"

namespace {
struct CountingSink final : cairn::drivers::BgeigieReadingSink {
  std::uint64_t readings = 0;
  void on_reading(const cairn::drivers::BgeigieReading&, cairn::Time) override { ++readings; }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  {
    cairn::drivers::BgeigieStreamParser stream;
    CountingSink sink;
    const auto* bytes = reinterpret_cast<const std::byte*>(data);
    for (std::size_t offset = 0; offset < size; offset += 7) {
      stream.feed(std::span<const std::byte>(bytes + offset, std::min<std::size_t>(7, size - offset)),
                  cairn::Time::from_ns(static_cast<std::int64_t>(offset)), sink);
    }
    const auto& c = stream.counters();
    if (sink.readings != c.readings || c.readings + c.comments + c.rejected != c.lines) std::abort();
  }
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
