// libFuzzer target: McapReader on arbitrary bytes. Opening may throw std::runtime_error (bad magic or
// header); everything after that must end with a status, never a crash, an out-of-bounds read or an
// allocation beyond the configured chunk limit.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "cairn/core/mcap_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cairn::McapReaderOptions options;
  options.max_chunk_uncompressed_bytes = 16u << 20;
  try {
    const cairn::McapReader reader(std::as_bytes(std::span<const std::uint8_t>(data, size)), options);
    std::uint64_t payload_bytes = 0;
    auto visit = [&](const cairn::McapMessageView& m) {
      payload_bytes += m.data.size();
      if (!m.data.empty()) payload_bytes += static_cast<std::uint8_t>(m.data.back());  // touch the last byte
      return true;
    };
    const auto linear = reader.read_messages(visit);
    if (linear.valid_end_offset > size) __builtin_trap();
    (void)reader.read_messages_indexed(visit);
    for (const auto& channel : reader.channels()) (void)reader.channel(channel.id);
  } catch (const std::runtime_error&) {
    // not an MCAP file: expected for most inputs
  }
  return 0;
}
