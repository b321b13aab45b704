#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): the checksum MCAP
// uses for chunks, the data section and the summary. Table-driven, slicing by 8 bytes at a time.

#include <cstddef>
#include <cstdint>
#include <span>

namespace cairn {

// CRC of `data` continuing from `previous`, the finished CRC of the bytes before it (0 for none), so
// crc32_ieee(b, crc32_ieee(a)) == crc32_ieee(a ++ b). Pure, thread-safe, allocation-free.
std::uint32_t crc32_ieee(std::span<const std::byte> data, std::uint32_t previous = 0);

}  // namespace cairn
