#pragma once
// Points a generated sample's sequences and strings at memory the caller owns, so writing serialises
// straight from the daemon's buffers (no copy into vectors, no allocation). `_release = false` tells
// Cyclone the buffer is not its to free. The memory must stay valid and unchanged until write() returns;
// nothing keeps the pointer afterwards.

#include <cstddef>
#include <cstdint>
#include <string>

namespace cairn::idl::dds {

template <typename Sequence, typename Element>
void point_at(Sequence& sequence, Element* data, std::size_t count) {
  sequence._buffer = data;
  sequence._length = static_cast<std::uint32_t>(count);
  sequence._maximum = static_cast<std::uint32_t>(count);
  sequence._release = false;
}

template <typename Sequence>
void clear_view(Sequence& sequence) {
  point_at(sequence, static_cast<decltype(sequence._buffer)>(nullptr), 0);
}

// Generated structs hold strings as `char*`; writing only reads them.
inline char* string_view_of(const std::string& s) { return const_cast<char*>(s.c_str()); }

}  // namespace cairn::idl::dds
