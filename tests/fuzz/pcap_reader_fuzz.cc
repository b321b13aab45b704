// libFuzzer target: PcapReader over an in-memory capture (classic pcap / pcapng, any link layer,
// IPv4 fragments) must never crash, hang or deliver a payload outside the input's bounds.

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/pcap/pcap_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cairn::drivers;
  auto reader = PcapReader::from_memory(std::as_bytes(std::span<const std::uint8_t>(data, size)));
  if (!reader) return 0;
  std::size_t total = 0;
  (void)(*reader)->for_each([&](const UdpDatagram& d) {
    for (std::byte b : d.payload) total += static_cast<std::size_t>(b);  // touch every byte
  });
  if ((*reader)->stats().datagrams > (*reader)->stats().frames) __builtin_trap();
  return total == SIZE_MAX ? 1 : 0;
}
