#pragma once
// Meaning of the 1-byte payload of an Xsens Error message (MID 0x42), protocols.md §3.4.

#include <cstdint>
#include <string>

namespace cairn::drivers {

// The §3.4 text for `code`, or nullptr for a code not in the table.
const char* xsens_error_text(std::uint8_t code);

// "error 33 (0x21): Invalid parameter" / "error 99 (0x63): unknown error code".
std::string describe_xsens_error(std::uint8_t code);

}  // namespace cairn::drivers
