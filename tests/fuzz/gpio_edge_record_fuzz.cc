// libFuzzer target: GPIO edge record decoding on arbitrary bytes; an accepted record re-encodes to the
// identical 32 bytes.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "cairn/drivers/gpio/gpio_edge_record.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  const cairn::Result<GpioEdgeRecord> record = decode_gpio_edge_record(bytes);
  if (!record.ok()) return 0;
  std::array<std::byte, kGpioEdgeRecordBytes> again{};
  if (!encode_gpio_edge_record(*record, again).ok()) std::abort();
  if (!std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) std::abort();
  return 0;
}
